// Node certificates (kernels/node_certificates.h), the shortcut that settles a point by one
// certified node: every certificate a render fills holds by brute force (exactly one primitive
// within r + 3 spawn offsets, the reach of a segment to the node, and every stored node within
// 2r on the node's side of it stores the same bytes), renders use them, and recomputing the mesh for a moved light forgets them (the
// picture equals a fresh build's). That pictures stay bit-identical to the literal algorithm
// is image_compare_test's LmmShortcutsChangeNoBit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "lmm/scene.h"
// (keep the order above)
#include "geom/grid_data.h"
#include "geom/light_mesh_data.h"
#include "kernels/light_mesh.h"
#include "render_job.h"
#include "test_support.h"

namespace lmm {
namespace {

using detail::Vec3;

// The side of y relative to primitive p, written out here rather than taken from the library:
// distance from a polygon's or flat triangle's plane, from a sphere's surface, signed distance
// to a box (negative inside).
template <class S>
double side_of(const detail::Prim<S>& p, const Vec3<S>& ys) {
    const double y[3] = {double(ys.x), double(ys.y), double(ys.z)};
    auto v = [](const Vec3<S>& a) {
        return std::vector<double>{double(a.x), double(a.y), double(a.z)};
    };
    if (p.kind == detail::prim_sphere) {
        const auto c = v(p.a);
        const double d = std::sqrt((y[0] - c[0]) * (y[0] - c[0]) + (y[1] - c[1]) * (y[1] - c[1]) +
                                   (y[2] - c[2]) * (y[2] - c[2]));
        return d - double(p.b.x);
    }
    if (p.kind == detail::prim_box) {
        const auto lo = v(p.a), hi = v(p.b);
        double inset = HUGE_VAL, out2 = 0;
        for (int a = 0; a < 3; ++a) {
            inset = std::min(inset, std::min(y[a] - lo[a], hi[a] - y[a]));
            const double e = std::max(std::max(lo[a] - y[a], y[a] - hi[a]), 0.0);
            out2 += e * e;
        }
        return inset > 0 ? -inset : std::sqrt(out2);
    }
    std::vector<double> n(3);
    double d = 0;
    if (p.kind == detail::prim_polygon) {
        n = v(p.a), d = double(p.b.x);
    } else {  // flat triangle: a = v0, b = v1 - v0, c = v2 - v0
        const auto b = v(p.b), c = v(p.c), a0 = v(p.a);
        n = {b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
        const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (double& e : n) e /= len;
        d = n[0] * a0[0] + n[1] * a0[1] + n[2] * a0[2];
    }
    return n[0] * y[0] + n[1] * y[1] + n[2] * y[2] - d;
}

// Squared distance from x to p's bounding box.
template <class S>
double box_distance2(const detail::Prim<S>& p, const Vec3<S>& x) {
    double e2 = 0;
    for (int a = 0; a < 3; ++a) {
        const double e = std::max(std::max(double(p.lo[a]) - double(x[a]),
                                           double(x[a]) - double(p.hi[a])), 0.0);
        e2 += e * e;
    }
    return e2;
}

struct CertCheck {
    uint64_t bricks_done = 0, certified = 0, checked = 0, violations = 0;
    std::string first;
};

// Checks up to `sample` certified nodes (all when 0) of every brick whose certificates a
// render filled.
template <class S>
CertCheck check_certificates(const detail::GridData<S>& g, const detail::LightMeshData<S>& lm,
                             size_t sample) {
    CertCheck out;
    const double tol = double(detail::certificate_tolerance(lm));
    // The reach of a segment to the node (r + 3 spawn offsets), with the tolerance.
    const double near_r = double(lm.r) + 3 * double(g.spawn_offset) + tol,
                 R = 2 * double(lm.r) + tol;
    const int32_t span = int32_t(std::floor(R / double(lm.h)));
    struct Node {
        int32_t i, j, k;
        uint32_t idx;
    };
    std::vector<Node> certified;
    for (uint32_t ub = 0; ub < lm.bricks; ++ub) {
        const uint32_t st = (lm.cert_state[ub >> 4] >> (2 * (ub & 15))) & 3u;
        if (st != detail::cert_done) continue;
        ++out.bricks_done;
        int32_t bc[3];
        lm.brick_xyz(ub, &bc[0], &bc[1], &bc[2]);
        uint32_t idx = lm.node_first[ub];
        for (int s = 0; s < 64; ++s) {
            if (!((lm.node_mask[ub] >> s) & 1)) continue;
            if ((lm.cert_bits[idx >> 5] >> (idx & 31)) & 1u)
                certified.push_back({4 * bc[0] + (s & 3), 4 * bc[1] + ((s >> 2) & 3),
                                     4 * bc[2] + (s >> 4), idx});
            ++idx;
        }
    }
    out.certified = certified.size();
    if (sample && certified.size() > sample) {
        std::mt19937 rng(7);
        std::shuffle(certified.begin(), certified.end(), rng);
        certified.resize(sample);
    }
    auto fail = [&](const std::string& what) {
        if (!out.violations++) out.first = what;
    };
    for (const Node& nd : certified) {
        ++out.checked;
        const Vec3<S> x = lm.node(nd.i, nd.j, nd.k);
        // Exactly one primitive within the reach of a segment (bounding box; a sphere also by its
        // centre): so no other can block a segment to the node.
        int count = 0;
        uint32_t pid = 0;
        for (uint32_t id = 0; id < g.prim_count; ++id) {
            const detail::Prim<S>& p = g.prims[id];
            bool near = box_distance2(p, x) <= near_r * near_r;
            if (near && p.kind == detail::prim_sphere) near = side_of(p, x) <= near_r;
            if (near) ++count, pid = id;
        }
        const detail::Prim<S>& p = g.prims[pid];
        if (count != 1 || (p.kind == detail::prim_triangle && p.first != detail::no_normals)) {
            fail("node (" + std::to_string(nd.i) + "," + std::to_string(nd.j) + "," +
                 std::to_string(nd.k) + ") certified with " + std::to_string(count) +
                 " primitives near");
            continue;
        }
        const double sx = side_of(p, x);
        if (!(std::fabs(sx) > tol)) {
            fail("certified node on the surface");
            continue;
        }
        const double sg = sx > 0 ? 1 : -1;
        const uint8_t* qx = lm.q + size_t(nd.idx) * lm.lights;
        for (int32_t k = nd.k - span; k <= nd.k + span; ++k)
            for (int32_t j = nd.j - span; j <= nd.j + span; ++j)
                for (int32_t i = nd.i - span; i <= nd.i + span; ++i) {
                    if (i < 0 || j < 0 || k < 0 || i >= lm.dims[0] || j >= lm.dims[1] ||
                        k >= lm.dims[2])
                        continue;
                    const int64_t f = lm.find(i, j, k);
                    if (f < 0) continue;
                    const Vec3<S> y = lm.node(i, j, k);
                    double d2 = 0;
                    for (int a = 0; a < 3; ++a)
                        d2 += (double(y[a]) - double(x[a])) * (double(y[a]) - double(x[a]));
                    if (d2 > R * R || sg * side_of(p, y) <= -tol) continue;
                    if (std::memcmp(lm.q + size_t(f) * lm.lights, qx, lm.lights) != 0)
                        fail("node (" + std::to_string(nd.i) + "," + std::to_string(nd.j) + "," +
                             std::to_string(nd.k) + ") certified, but (" + std::to_string(i) +
                             "," + std::to_string(j) + "," + std::to_string(k) +
                             ") on its side within 2r stores other bytes");
                }
    }
    return out;
}

// A scene with every primitive kind that can carry certificates (sphere, box, polygon, flat
// triangle), one transmitting, under two lights.
test::SceneBuilder mixed_scene() {
    test::SceneBuilder sb;
    const uint32_t floor = sb.material(0.8f), glass = sb.material(0.2f, 0.3f, 0.6f, 1.3f),
                   matte = sb.material(0.7f, 0.2f);
    sb.polygon({{-4, 0, -4}, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4}}, floor);
    sb.box({-2.5f, 0.01f, -1}, {-1, 1.2f, 0.5f}, matte);
    sb.sphere({1.2f, 1.0f, 0}, 0.9f, glass);
    sb.triangle({-0.5f, 0.02f, 1.5f}, {0.8f, 0.02f, 2.2f}, {0.1f, 1.6f, 1.8f}, matte);
    sb.light({-3, 5, 3}, {0.6f, 0.6f, 0.6f});
    sb.light({3, 4, 2}, {0.5f, 0.5f, 0.5f});
    sb.camera = Camera{{0, 3, 8}, {0, 0.6f, 0}, {0, 1, 0}, 45.0f, 96, 72};
    return sb;
}

host::JobOptions lmm_job(Path path) {
    host::JobOptions o;
    o.method = Method::lmm;
    o.path = path;
    o.h = 0.15f;
    o.ki = 2.0f;
    o.threads = 2;
    return o;
}

template <class S>
void expect_sound(const SceneDesc& sc, Path path, size_t sample, const std::string& name) {
    host::Prepared prep;
    host::Frame frame;
    std::string err;
    ASSERT_TRUE(host::run(sc, lmm_job(path), &prep, &frame, &err)) << err;
    EXPECT_GT(frame.stats.lmm_certified_points, 0u) << name << ": no point used a certificate";
    const CertCheck c = check_certificates(detail::grid_data<S>(prep.grid.data),
                                           detail::light_mesh_data<S>(prep.mesh.data), sample);
    std::printf("%s %s: %llu bricks certified, %llu nodes certified, %llu checked, "
                "%llu points settled by one of %llu\n",
                name.c_str(), path == Path::simd ? "simd" : "reference",
                (unsigned long long)c.bricks_done,
                (unsigned long long)c.certified,
                (unsigned long long)c.checked,
                (unsigned long long)frame.stats.lmm_certified_points,
                (unsigned long long)frame.stats.lmm_points);
    EXPECT_GT(c.certified, 0u) << name;
    EXPECT_EQ(c.violations, 0u) << name << ": " << c.first;
}

TEST(NodeCertificates, HoldByBruteForceOnThePaperScenes) {
    for (const char* name : {"fig1.nff", "fig5.nff"}) {
        nff::NffScene nff;
        ASSERT_TRUE(test::load_scene(name, &nff));
        nff.camera.width = 160, nff.camera.height = 120;
        expect_sound<float>(nff.desc(), Path::simd, 3000, name);
        expect_sound<double>(nff.desc(), Path::reference, 1500, name);
    }
}

TEST(NodeCertificates, HoldByBruteForceOnEveryPrimitiveKind) {
    const test::SceneBuilder sb = mixed_scene();
    expect_sound<float>(sb.desc(), Path::simd, 0, "mixed");
    expect_sound<double>(sb.desc(), Path::reference, 0, "mixed");
}

// light_mesh_compute for moved lights forgets the certificates of the old bytes: the picture
// after recomputing (no init) is the one a fresh build gives, bit for bit.
TEST(NodeCertificates, RecomputingForgetsThem) {
    test::SceneBuilder sb = mixed_scene();
    for (Path path : {Path::simd, Path::reference}) {
        const host::JobOptions o = lmm_job(path);
        host::Prepared reused;
        host::Frame before, after, fresh_frame;
        std::string err;
        ASSERT_TRUE(host::run(sb.desc(), o, &reused, &before, &err)) << err;
        test::SceneBuilder moved = sb;
        moved.lights[0].position = {2.5f, 3.0f, -2.0f};
        moved.lights[1].position = {-1.0f, 6.0f, 1.0f};
        const SceneDesc md = moved.desc();
        Diagnostic d;
        ASSERT_EQ(light_mesh_compute(md, reused.grid, reused.mesh, path, 0,
                                     reused.mesh.brick_count, &d),
                  Status::ok)
            << d.message;
        ASSERT_TRUE(host::render(md, reused, o, &after, &err)) << err;
        host::Prepared fresh;
        ASSERT_TRUE(host::run(md, o, &fresh, &fresh_frame, &err)) << err;
        ASSERT_EQ(after.rgb.size(), fresh_frame.rgb.size());
        EXPECT_EQ(std::memcmp(after.rgb.data(), fresh_frame.rgb.data(),
                              after.rgb.size() * sizeof(float)),
                  0)
            << (path == Path::simd ? "simd" : "reference");
        EXPECT_GT(after.stats.lmm_certified_points, 0u);
        EXPECT_NE(std::memcmp(before.rgb.data(), after.rgb.data(),
                              after.rgb.size() * sizeof(float)),
                  0)
            << "moving the lights changed nothing: the test shows nothing";
    }
}

// Renders sc with options o (shortcuts on: *prep, *with) and again without shortcuts, and
// expects the two pictures bit for bit equal.
void expect_shortcuts_change_no_bit(const SceneDesc& sc, host::JobOptions o,
                                    host::Prepared* prep, host::Frame* with,
                                    const std::string& name) {
    host::Frame without;
    host::Prepared literal;
    std::string err;
    o.lmm_shortcuts = true;
    ASSERT_TRUE(host::run(sc, o, prep, with, &err)) << name << ": " << err;
    o.lmm_shortcuts = false;
    ASSERT_TRUE(host::run(sc, o, &literal, &without, &err)) << name << ": " << err;
    ASSERT_EQ(with->rgb.size(), without.rgb.size()) << name;
    size_t differ = 0;
    for (size_t k = 0; k < with->rgb.size(); ++k)
        differ += std::memcmp(&with->rgb[k], &without.rgb[k], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u) << name << ": channels differ";
}

// The shortcuts (certificates among them) are exact with several lights too, where a node's
// bytes must agree for every light: fig1 with its light replaced by 3, 4 and 6 lights around it
// (the 4-light case packs bytes differently from the others in the kernels' sums), both paths,
// the pictures with and without shortcuts bit for bit.
TEST(NodeCertificates, ShortcutsChangeNoBitWithSeveralLights) {
    nff::NffScene base;
    ASSERT_TRUE(test::load_scene("fig1.nff", &base));
    base.camera.width = 160, base.camera.height = 120;
    const PointLight l = base.lights.at(0);
    for (int n : {3, 4, 6}) {
        nff::NffScene sc = base;
        sc.lights.clear();
        for (int i = 0; i < n; ++i) {
            const double a = 6.283185307179586 * i / n;
            PointLight q = l;
            q.position.x = l.position.x + float(3 * std::cos(a));
            q.position.z = l.position.z + float(3 * std::sin(a));
            q.intensity = {l.intensity.x / float(n), l.intensity.y / float(n),
                           l.intensity.z / float(n)};
            sc.lights.push_back(q);
        }
        for (Path path : {Path::simd, Path::reference}) {
            host::Frame with;
            host::Prepared prep;
            expect_shortcuts_change_no_bit(
                sc.desc(), lmm_job(path), &prep, &with,
                std::to_string(n) + " lights, " + (path == Path::simd ? "simd" : "reference"));
            EXPECT_GT(with.stats.lmm_certified_points, 0u) << n << " lights";
        }
    }
}

// The shortcuts (the probe's group node and the lanes' own and neighbouring front nodes, the
// walks, the group pass) are exact across lattice settings, and where the candidate box tests
// may not be skipped: fig1 at 160x120 for several (h, kI), and moved 100 units along x (its
// lattice step is then small against the coordinates, so every box test runs), simd path,
// the pictures with and without shortcuts bit for bit.
TEST(NodeCertificates, ShortcutsChangeNoBitAcrossSettings) {
    nff::NffScene base;
    ASSERT_TRUE(test::load_scene("fig1.nff", &base));
    base.camera.width = 160, base.camera.height = 120;
    struct Case {
        float h, ki, dx;
    };
    for (const Case& c : {Case{0.05f, 2.0f, 0.0f}, Case{0.15f, 1.25f, 0.0f},
                          Case{0.15f, 3.0f, 0.0f}, Case{0.3f, 1.0f, 0.0f},
                          Case{0.15f, 2.0f, 100.0f}}) {
        nff::NffScene sc = base;
        for (Sphere& sp : sc.spheres) sp.centre.x += c.dx;
        for (Float3& v : sc.polygon_vertices) v.x += c.dx;
        for (PointLight& l : sc.lights) l.position.x += c.dx;
        sc.camera.from.x += c.dx, sc.camera.at.x += c.dx;
        const std::string name = "h " + std::to_string(c.h) + ", kI " + std::to_string(c.ki) +
                                 ", moved " + std::to_string(c.dx);
        host::JobOptions o = lmm_job(Path::simd);
        o.h = c.h, o.ki = c.ki;
        host::Frame with;
        host::Prepared p1;
        expect_shortcuts_change_no_bit(sc.desc(), o, &p1, &with, name);
        EXPECT_GT(with.stats.lmm_certified_points, with.stats.lmm_points / 2) << name;
        if (c.dx != 0) {
            EXPECT_FALSE(
                detail::candidate_box_implied(detail::light_mesh_data<float>(p1.mesh.data)))
                << name << ": the box tests were skipped, the case shows nothing";
        }
    }
}

}  // namespace
}  // namespace lmm
