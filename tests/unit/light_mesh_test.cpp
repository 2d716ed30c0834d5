// The light mesh (SPEC section 3, lmm/light_mesh.h): 8-bit quantization rounds half up, the
// stored node set is sparse and holds exactly the usable nodes (farther than eps and within r
// of a surface), stored visibility is the transmittance from the node to the light, and the
// size query and parameter checks behave as documented.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

// geom/distance.h uses SceneDesc without including lmm/scene.h (reported): include it first.
#include "lmm/scene.h"
// (keep the order above)
#include "geom/distance.h"
#include "geom/grid_data.h"
#include "geom/light_mesh_data.h"
#include "kernels/intersect.h"
#include "kernels/light_mesh.h"
#include "port.h"
#include "test_support.h"

namespace lmm {
namespace {

using detail::Vec3;
namespace num = detail::num;

// SPEC: q = floor(255 v + 0.5), round half up; T = 0.7 gives the exact tie 255 * 0.7 = 178.5,
// which must round up to 179 in every number type (the float product 0.7f * 255 is 178.4999).
TEST(LightMeshQuantize, TieOfSevenTenthsRoundsUp) {
    EXPECT_EQ(detail::quantize_visibility<double>(0.7), 179.0);
    EXPECT_EQ(detail::quantize_visibility<float>(0.7f), 179.0f);
    const port::Real q = detail::quantize_visibility<port::Real>(port::Real(0.7f));
    for (int k = 0; k < num::lanes<port::Real>; ++k) EXPECT_EQ(num::lane(q, k), 179.0f);
    // The ends of the range, and T^2 = 0.49 (124.95 -> 125).
    EXPECT_EQ(detail::quantize_visibility<double>(0.0), 0.0);
    EXPECT_EQ(detail::quantize_visibility<double>(1.0), 255.0);
    EXPECT_EQ(detail::quantize_visibility<float>(1.0f), 255.0f);
    EXPECT_EQ(detail::quantize_visibility<double>(0.7 * 0.7), 125.0);
}

// |q / 255 - v| <= half a step (plus 1e-6 for the documented tie bias) over [0, 1], including
// every exact tie (k + 0.5) / 255, in double and float.
TEST(LightMeshQuantize, ErrorIsAtMostHalfAStep) {
    const double bound = 0.5 / 255 + 1e-6;
    std::vector<double> vs;
    for (int i = 0; i <= 100000; ++i) vs.push_back(i / 100000.0);
    for (int k = 0; k < 255; ++k) vs.push_back((k + 0.5) / 255.0);
    for (double v : vs) {
        const double qd = detail::quantize_visibility<double>(v);
        const float qf = detail::quantize_visibility<float>(float(v));
        ASSERT_LE(std::fabs(qd / 255 - v), bound) << "v = " << v;
        ASSERT_LE(std::fabs(double(qf) / 255 - double(float(v))), bound) << "v = " << v;
        ASSERT_GE(qd, 0.0);
        ASSERT_LE(qd, 255.0);
        ASSERT_EQ(qd, std::floor(qd));
    }
}

// Transmittance of the straight segment x -> light by brute force over every primitive:
// product of T over all crossings, 0 if opaque (SPEC formula (1)).
template <class S>
S brute_transmittance(const detail::GridData<S>& g, const Vec3<S>& x, const Float3& lp) {
    const Vec3<S> to = Vec3<S>(S(lp.x), S(lp.y), S(lp.z)) - x;
    const S dist = detail::length(to);
    const Vec3<S> dir = to * (S(1) / dist);
    S v = 1;
    for (uint32_t p = 0; p < g.prim_count; ++p) {
        const detail::Roots<S> r = detail::intersect(g.prims[p], g.poly2d, x, dir);
        if (r.m0 && r.t0 > 0 && r.t0 < dist) v *= g.prims[p].transmit;
        if (r.m1 && r.t1 > 0 && r.t1 < dist) v *= g.prims[p].transmit;
    }
    return v;
}

// One built light mesh of fig1.nff (h = 0.05, kI = 2) on the reference path, shared by the
// tests below (building it is the expensive part).
class Fig1Mesh : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        st_ = new State;
        if (!test::load_scene("fig1.nff", &st_->nff)) return;
        st_->scene = st_->nff.desc();
        if (!test::build_grid(st_->scene, Precision::f64, &st_->grid)) return;
        st_->ok = bool(test::build_mesh(st_->scene, st_->grid.grid, 0.05f, 2.0f, Path::reference,
                                        &st_->mesh));
    }
    static void TearDownTestSuite() {
        delete st_;
        st_ = nullptr;
    }
    void SetUp() override { ASSERT_TRUE(st_ && st_->ok) << "fig1 light mesh did not build"; }

    struct State {
        nff::NffScene nff;
        SceneDesc scene;
        test::BuiltGrid grid;
        test::BuiltMesh mesh;
        bool ok = false;
    };
    static State* st_;

    struct Node {
        int32_t i, j, k;
        uint32_t index;
    };
    // Every stored node with its lattice coordinates, from the brick masks.
    static std::vector<Node> stored_nodes(const detail::LightMeshData<double>& m) {
        std::vector<Node> out;
        for (uint32_t ub = 0; ub < m.bricks; ++ub) {
            int32_t bc[3];
            m.brick_xyz(ub, &bc[0], &bc[1], &bc[2]);
            uint32_t at = m.node_first[ub];
            for (int nb = 0; nb < 64; ++nb)
                if ((m.node_mask[ub] >> nb) & 1)
                    out.push_back({4 * bc[0] + (nb & 3), 4 * bc[1] + ((nb >> 2) & 3),
                                   4 * bc[2] + (nb >> 4), at++});
        }
        return out;
    }
    static std::vector<Node> sample(const std::vector<Node>& all, size_t n, uint32_t seed) {
        std::mt19937 rng(seed);
        std::uniform_int_distribution<size_t> pick(0, all.size() - 1);
        std::vector<Node> s;
        for (size_t k = 0; k < n; ++k) s.push_back(all[pick(rng)]);
        return s;
    }
};
Fig1Mesh::State* Fig1Mesh::st_ = nullptr;

TEST_F(Fig1Mesh, StorageIsAtMostAFifthOfTheDenseLattice) {
    const LightMesh& m = st_->mesh.mesh;
    EXPECT_EQ(m.light_count, 1u);
    EXPECT_EQ(m.dense_nodes, uint64_t(m.dims[0]) * m.dims[1] * m.dims[2]);
    EXPECT_EQ(m.dense_bytes, m.dense_nodes * m.light_count);
    EXPECT_GT(m.stored_nodes, 0u);
    EXPECT_LE(double(m.bytes), 0.2 * double(m.dense_bytes))
        << m.bytes << " bytes stored, dense lattice " << m.dense_bytes << "; " << m.stored_nodes
        << " node bytes in " << m.brick_count << " bricks";
    std::printf("fig1 h=0.05 kI=2: %zu bytes stored, %zu dense (%.1f %%), %llu of %llu nodes\n",
                m.bytes, m.dense_bytes, 100.0 * double(m.bytes) / double(m.dense_bytes),
                static_cast<unsigned long long>(m.stored_nodes),
                static_cast<unsigned long long>(m.dense_nodes));
}

// Each stored node is usable: its distance to the nearest surface (brute force over every
// primitive, geom/distance.h) is in (eps, r]. Lookup by lattice coordinates finds it again.
TEST_F(Fig1Mesh, StoredNodesAreWithinRAndFartherThanEps) {
    const auto& g = detail::grid_data<double>(st_->grid.grid.data);
    const auto& m = detail::light_mesh_data<double>(st_->mesh.mesh.data);
    const std::vector<Node> all = stored_nodes(m);
    ASSERT_EQ(all.size(), st_->mesh.mesh.stored_nodes);
    EXPECT_DOUBLE_EQ(m.r, 2.0 * double(0.05f));
    for (const Node& n : sample(all, 2000, 2024)) {
        ASSERT_EQ(m.find(n.i, n.j, n.k), int64_t(n.index));
        const Vec3<double> x = m.node(n.i, n.j, n.k);
        double d = std::numeric_limits<double>::max();
        for (uint32_t p = 0; p < g.prim_count; ++p)
            d = std::min(d, detail::distance_to_prim(g, st_->scene, g.prims[p], x));
        EXPECT_GT(d, m.eps) << "node (" << n.i << "," << n.j << "," << n.k << ")";
        EXPECT_LE(d, m.r) << "node (" << n.i << "," << n.j << "," << n.k << ")";
    }
}

// A node's byte is the quantized transmittance of the straight segment node -> light, found
// here by brute force over every primitive (product of T over all crossings, 0 if opaque).
// Every stored node.
TEST_F(Fig1Mesh, NodeVisibilityIsTheTransmittanceToTheLight) {
    const auto& g = detail::grid_data<double>(st_->grid.grid.data);
    const auto& m = detail::light_mesh_data<double>(st_->mesh.mesh.data);
    int dark = 0, lit = 0, partial = 0, wrong = 0;
    for (const Node& n : stored_nodes(m)) {
        const double v =
            brute_transmittance(g, m.node(n.i, n.j, n.k), st_->scene.lights[0].position);
        const double want = detail::quantize_visibility<double>(v);
        const int got = m.q[size_t(n.index) * m.lights];
        if (got != int(want) && ++wrong <= 5)
            ADD_FAILURE() << "node (" << n.i << "," << n.j << "," << n.k << "): byte " << got
                          << ", transmittance " << v;
        dark += got == 0, lit += got == 255, partial += got > 0 && got < 255;
    }
    EXPECT_EQ(wrong, 0);
    // The nodes must include shadow, light and the semitransparent sphere's half shadow.
    EXPECT_GT(dark, 0);
    EXPECT_GT(lit, 0);
    EXPECT_GT(partial, 0);
}

// The same on the SIMD path (h = 0.15, floats, packets of nodes), for the scene's light and
// a ring of 4 around it: every stored node's byte is the brute-force transmittance in floats.
// The segments from the nodes beside the table's faces (outside the grid) to the light cross
// those faces at the grid entry, which the grid walk once lost.
TEST(Fig1SimdMesh, NodeVisibilityIsTheTransmittanceToTheLight) {
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene("fig1.nff", &nff));
    SceneDesc scene = nff.desc();
    std::vector<PointLight> lights(scene.lights, scene.lights + 1);
    for (int i = 0; i < 4; ++i) {
        PointLight l = lights[0];
        const double a = 2 * 3.14159265358979 * i / 4;
        l.position = {float(l.position.x + 3 * std::cos(a)), l.position.y,
                      float(l.position.z + 3 * std::sin(a))};
        lights.push_back(l);
    }
    scene.lights = lights.data(), scene.light_count = uint32_t(lights.size());
    test::BuiltGrid grid;
    ASSERT_TRUE(test::build_grid(scene, Precision::f32, &grid));
    test::BuiltMesh mesh;
    ASSERT_TRUE(test::build_mesh(scene, grid.grid, 0.15f, 2.0f, Path::simd, &mesh));
    const auto& g = detail::grid_data<float>(grid.grid.data);
    const auto& m = detail::light_mesh_data<float>(mesh.mesh.data);
    int wrong = 0, nodes = 0, dark = 0;
    for (uint32_t ub = 0; ub < m.bricks; ++ub) {
        int32_t bc[3];
        m.brick_xyz(ub, &bc[0], &bc[1], &bc[2]);
        uint32_t at = m.node_first[ub];
        for (int nb = 0; nb < 64; ++nb) {
            if (!((m.node_mask[ub] >> nb) & 1)) continue;
            const Vec3<float> x =
                m.node(4 * bc[0] + (nb & 3), 4 * bc[1] + ((nb >> 2) & 3), 4 * bc[2] + (nb >> 4));
            for (uint32_t li = 0; li < scene.light_count; ++li) {
                const float v = brute_transmittance(g, x, scene.lights[li].position);
                const int want = int(detail::quantize_visibility<float>(v));
                const int got = m.q[size_t(at) * m.lights + li];
                if (got != want && ++wrong <= 5)
                    ADD_FAILURE() << "node (" << x.x << ", " << x.y << ", " << x.z << "), light "
                                  << li << ": byte " << got << ", transmittance " << v;
                dark += got == 0;
            }
            ++at, ++nodes;
        }
    }
    EXPECT_EQ(wrong, 0);
    EXPECT_EQ(uint64_t(nodes), mesh.mesh.stored_nodes);
    EXPECT_GT(dark, nodes / 10);
}

class LightMeshApi : public ::testing::Test {
protected:
    void SetUp() override {
        ASSERT_TRUE(test::load_scene("fig1.nff", &nff));
        scene = nff.desc();
        ASSERT_TRUE(test::build_grid(scene, Precision::f32, &grid));
    }
    nff::NffScene nff;
    SceneDesc scene;
    test::BuiltGrid grid;
};

TEST_F(LightMeshApi, SizeQueryIsExactAndTheTailUntouched) {
    LightMeshParams lp;
    lp.h = 0.15f, lp.ki = 2.0f;
    size_t n = 0;
    Diagnostic d;
    ASSERT_EQ(light_mesh_required_bytes(scene, grid.grid, lp, &n, &d), Status::ok) << d.message;
    {
        test::CanaryBuffer buf(n - 1);
        LightMesh m;
        Diagnostic dd;
        EXPECT_EQ(light_mesh_init(scene, grid.grid, lp, buf.data(), n - 1, &m, &dd),
                  Status::buffer_too_small);
        EXPECT_EQ(dd.bytes_needed, n);
        EXPECT_STRNE(dd.message, "");
        EXPECT_TRUE(buf.tail_intact());
    }
    {
        test::CanaryBuffer buf(n + 8);
        LightMesh m;
        Diagnostic dd;
        EXPECT_EQ(light_mesh_init(scene, grid.grid, lp, buf.data() + 8, n, &m, &dd),
                  Status::misaligned);
        EXPECT_STRNE(dd.message, "");
    }
    test::CanaryBuffer buf(n);
    LightMesh m;
    ASSERT_EQ(light_mesh_init(scene, grid.grid, lp, buf.data(), n, &m, &d), Status::ok)
        << d.message;
    EXPECT_EQ(m.bytes, n);
    EXPECT_TRUE(buf.tail_intact()) << "light_mesh_init wrote past its " << n << " bytes";
    ASSERT_EQ(light_mesh_compute(scene, grid.grid, m, Path::simd, 0, m.brick_count, &d),
              Status::ok)
        << d.message;
    EXPECT_TRUE(buf.tail_intact()) << "light_mesh_compute wrote past its " << n << " bytes";
    // Bricks beyond the mesh, and a reference compute on a float grid, are refused.
    Diagnostic dd;
    EXPECT_EQ(light_mesh_compute(scene, grid.grid, m, Path::simd, 0, m.brick_count + 1, &dd),
              Status::out_of_range);
    EXPECT_EQ(light_mesh_compute(scene, grid.grid, m, Path::reference, 0, 1, &dd),
              Status::invalid_argument);
}

TEST_F(LightMeshApi, BadHOrKiIsRejectedByName) {
    struct Case {
        float h, ki;
        const char* names;
    };
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    for (const Case& c : {Case{0.0f, 2.0f, "h"}, Case{-1.0f, 2.0f, "h"}, Case{nan, 2.0f, "h"},
                          Case{inf, 2.0f, "h"}, Case{0.15f, 0.0f, "kI"},
                          Case{0.15f, 4.5f, "kI"}, Case{0.15f, nan, "kI"},
                          Case{0.15f, -1.0f, "kI"}}) {
        LightMeshParams lp;
        lp.h = c.h, lp.ki = c.ki;
        const std::string what = std::string("h = ") + std::to_string(c.h) +
                                 ", kI = " + std::to_string(c.ki);
        // The message names the parameter: "h =" or "kI" (not just any letter h).
        const std::string key = std::string(c.names) == "h" ? "h =" : "kI";
        size_t n = 0;
        Diagnostic d;
        EXPECT_EQ(light_mesh_required_bytes(scene, grid.grid, lp, &n, &d),
                  Status::invalid_argument)
            << what;
        EXPECT_NE(std::string(d.message).find(key), std::string::npos)
            << what << ": message \"" << d.message << "\"";
        test::CanaryBuffer buf(1 << 16);
        LightMesh m;
        Diagnostic d2;
        EXPECT_EQ(light_mesh_init(scene, grid.grid, lp, buf.data(), buf.size(), &m, &d2),
                  Status::invalid_argument)
            << what;
        EXPECT_NE(std::string(d2.message).find(key), std::string::npos)
            << what << ": message \"" << d2.message << "\"";
    }
}

// The two box tests the shortcuts skip could only pass (kernels/light_mesh.h): where
// candidate_box_implied holds, every node that passes step 1 in floats lies in the point's
// candidate box; and from kI = 1.25 on, the front node of any point lies in it. Checked on
// random points of fig1's lattice, half of them within a few ulp of a plane where a bound of
// the box changes, with random normals.
TEST(CandidateBox, SkippedTestsCouldOnlyPass) {
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene("fig1.nff", &nff));
    const SceneDesc scene = nff.desc();
    test::BuiltGrid grid;
    ASSERT_TRUE(test::build_grid(scene, Precision::f32, &grid));
    for (const float ki : {1.25f, 2.0f, 3.0f}) {
        test::BuiltMesh mesh;
        ASSERT_TRUE(test::build_mesh(scene, grid.grid, 0.15f, ki, Path::simd, &mesh));
        const auto& lm = detail::light_mesh_data<float>(mesh.mesh.data);
        ASSERT_TRUE(detail::candidate_box_implied(lm)) << "kI " << ki;
        std::mt19937 rng(11);
        std::uniform_real_distribution<float> u01(0.0f, 1.0f);
        std::uniform_int_distribution<int> ulps(-4, 4);
        uint64_t within_r = 0, outside = 0, front_outside = 0;
        for (int sample = 0; sample < 20000; ++sample) {
            float p[3];
            for (int a = 0; a < 3; ++a) {
                const float lo_p = lm.origin[a] + lm.r;
                const float span = lm.h * float(lm.dims[a] - 1) - 2 * lm.r;
                p[a] = lo_p + span * u01(rng);
                if (sample % 2) {  // a few ulp from a plane where the lower bound steps
                    const float step = std::round((p[a] - lm.origin[a] - lm.r) / lm.h);
                    p[a] = lm.origin[a] + lm.r + lm.h * step;
                    for (int k = ulps(rng); k != 0; k += k > 0 ? -1 : 1)
                        p[a] = std::nextafter(p[a], k > 0 ? HUGE_VALF : -HUGE_VALF);
                }
            }
            const Vec3<float> P(p[0], p[1], p[2]);
            int32_t lo[3], hi[3];
            detail::candidate_box(lm, P, P, lo, hi);
            // The box grown by two nodes each way, clamped to the lattice.
            int32_t glo[3], ghi[3];
            for (int a = 0; a < 3; ++a)
                glo[a] = std::max(lo[a] - 2, 0), ghi[a] = std::min(hi[a] + 2, lm.dims[a] - 1);
            for (int32_t k = glo[2]; k <= ghi[2]; ++k)
                for (int32_t j = glo[1]; j <= ghi[1]; ++j)
                    for (int32_t i = glo[0]; i <= ghi[0]; ++i) {
                        const Vec3<float> dx = lm.node(i, j, k) - P;
                        if (!(dot(dx, dx) <= lm.r2)) continue;
                        ++within_r;
                        outside += i < lo[0] || i > hi[0] || j < lo[1] || j > hi[1] ||
                                   k < lo[2] || k > hi[2];
                    }
            // The front node for a random normal, as front_node_packet places it.
            Vec3<float> n(u01(rng) - 0.5f, u01(rng) - 0.5f, u01(rng) - 0.5f);
            n = normalize(n);
            float fx, fy, fz;
            detail::front_node_packet<float, float>(lm, P, n, true, nullptr, &fx, &fy, &fz);
            const int32_t f[3] = {int32_t(fx), int32_t(fy), int32_t(fz)};
            for (int a = 0; a < 3; ++a) front_outside += f[a] < lo[a] || f[a] > hi[a];
        }
        EXPECT_GT(within_r, 100000u) << "kI " << ki;
        EXPECT_EQ(outside, 0u) << "kI " << ki << ": nodes within r outside the candidate box";
        EXPECT_EQ(front_outside, 0u) << "kI " << ki << ": front nodes outside the candidate box";
    }
    // At h = 0.05 the step is too small against fig1's coordinates: the box tests stay.
    test::BuiltMesh fine;
    ASSERT_TRUE(test::build_mesh(scene, grid.grid, 0.05f, 2.0f, Path::simd, &fine));
    EXPECT_FALSE(detail::candidate_box_implied(detail::light_mesh_data<float>(fine.mesh.data)));
}


// Node rays without the grid (kernels/node_rays.h): for every brick of a mesh and every light,
// the primitives the cull keeps give each packet of node rays the transmittance the grid walk
// gives, bit for bit, on the reference and the SIMD number types. The lights are the scenes'
// own, a ring of 4 around fig1's, and lights placed where the cull's tests are at their
// limits: on the table top's plane, inside the semitransparent sphere and right above a
// brick. fig5 holds two semitransparent spheres, so some bricks must take the grid walk.
template <class Real>
void expect_direct_node_rays_match_the_grid(const char* file, float h,
                                            const std::vector<Float3>& extra_lights,
                                            bool expect_fallback) {
    using S = num::Scalar<Real>;
    constexpr int L = num::lanes<Real>;
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene(file, &nff));
    SceneDesc scene = nff.desc();
    std::vector<PointLight> lights(scene.lights, scene.lights + scene.light_count);
    for (const Float3& at : extra_lights) {
        PointLight l = lights[0];
        l.position = at;
        lights.push_back(l);
    }
    scene.lights = lights.data(), scene.light_count = uint32_t(lights.size());
    const bool f64 = std::is_same<S, double>::value;
    test::BuiltGrid grid;
    ASSERT_TRUE(test::build_grid(scene, f64 ? Precision::f64 : Precision::f32, &grid));
    test::BuiltMesh mesh;
    ASSERT_TRUE(test::build_mesh(scene, grid.grid, h, 2.0f, f64 ? Path::reference : Path::simd,
                                 &mesh));
    const auto& g = detail::grid_data<S>(grid.grid.data);
    const auto& m = detail::light_mesh_data<S>(mesh.mesh.data);
    ASSERT_LE(g.prim_count, detail::direct_node_ray_prims);
    uint64_t direct = 0, walked = 0, kept_sum = 0, rays = 0, mismatches = 0, shadowed = 0;
    const detail::NodeRayCull<S> cull(g);
    uint32_t kept[detail::direct_node_ray_prims];
    for (uint32_t ub = 0; ub < m.bricks; ++ub) {
        int32_t bc[3];
        m.brick_xyz(ub, &bc[0], &bc[1], &bc[2]);
        const Vec3<S> lo = m.node(4 * bc[0], 4 * bc[1], 4 * bc[2]);
        const Vec3<S> hi = m.node(4 * bc[0] + 3, 4 * bc[1] + 3, 4 * bc[2] + 3);
        alignas(64) S xs[64], ys[64], zs[64];
        int n = 0;
        for (int nb = 0; nb < 64; ++nb)
            if ((m.node_mask[ub] >> nb) & 1) {
                const Vec3<S> x = m.node(4 * bc[0] + (nb & 3), 4 * bc[1] + ((nb >> 2) & 3),
                                         4 * bc[2] + (nb >> 4));
                xs[n] = x.x, ys[n] = x.y, zs[n] = x.z, ++n;
            }
        for (uint32_t li = 0; li < scene.light_count; ++li) {
            const Float3& lp = scene.lights[li].position;
            const Vec3<S> ls(S(lp.x), S(lp.y), S(lp.z));
            const int kn = cull.template keep<Real>(lo, hi, ls, kept);
            if (kn < 0) {
                ++walked;
                continue;
            }
            ++direct, kept_sum += uint64_t(kn);
            for (int base = 0; base < n; base += L) {
                alignas(64) S px[L], py[L], pz[L];
                for (int k = 0; k < L; ++k) {
                    const int at = std::min(base + k, n - 1);
                    px[k] = xs[at], py[k] = ys[at], pz[k] = zs[at];
                }
                const Vec3<Real> x(num::load<Real>(px), num::load<Real>(py), num::load<Real>(pz));
                const Vec3<Real> to = Vec3<Real>(ls) - x;
                const Real dist = detail::length(to);
                const Vec3<Real> dir = to * (num::constant<Real>(1.0) / dist);
                const num::Mask<Real> valid(true);
                alignas(64) S a[L], b[L];
                num::store(detail::node_ray_transmittance(g, kept, kn, x, dir, dist, valid), a);
                num::store(detail::transmittance(g, x, dir, dist, valid), b);
                for (int k = 0; k < L && base + k < n; ++k) {
                    ++rays;
                    shadowed += b[k] < S(1);
                    if (std::memcmp(&a[k], &b[k], sizeof(S)) != 0 && ++mismatches <= 5)
                        ADD_FAILURE() << file << " brick " << ub << " light " << li
                                      << " node (" << px[k] << ", " << py[k] << ", " << pz[k]
                                      << "): direct " << a[k] << ", grid walk " << b[k];
                }
            }
        }
    }
    EXPECT_EQ(mismatches, 0u) << file;
    EXPECT_GT(rays, 10000u) << file;
    EXPECT_GT(shadowed, rays / 20) << file << ": too few shadowed rays to test anything";
    // The cull keeps fewer primitives than the scene has (else it only costs).
    EXPECT_LT(double(kept_sum), 0.5 * double(direct) * double(g.prim_count)) << file;
    if (expect_fallback)
        EXPECT_GT(walked, 0u) << file;
    else
        EXPECT_EQ(walked, 0u) << file;
}

TEST(DirectNodeRays, EqualTheGridWalkBitForBit) {
    // fig1: the light ring of the benchmark, one on the table top's plane (y = 0), one inside
    // the semitransparent sphere (centre (1.4, 2, -0.5)), one just above a lattice node.
    std::vector<Float3> fig1_lights;
    for (int i = 0; i < 4; ++i) {
        const double a = 2 * 3.14159265358979 * i / 4;
        fig1_lights.push_back({float(-7 + 3 * std::cos(a)), 8.0f, float(1 + 3 * std::sin(a))});
    }
    // (Not at x = -8: from there the lines to a row of lattice nodes graze the table's edge
    // x = -6, y = -0.5 exactly, where either answer is rounding.)
    fig1_lights.push_back({-8.13f, 0.0f, 0.37f});
    fig1_lights.push_back({1.4f, 2.3f, -0.5f});
    fig1_lights.push_back({0.0f, 0.31f, 0.0f});
    expect_direct_node_rays_match_the_grid<double>("fig1.nff", 0.15f, fig1_lights, false);
    expect_direct_node_rays_match_the_grid<port::Real>("fig1.nff", 0.15f, fig1_lights, false);
    expect_direct_node_rays_match_the_grid<port::Real>("fig1.nff", 0.3f, fig1_lights, false);
    expect_direct_node_rays_match_the_grid<double>("fig5.nff", 0.15f, {}, true);
    expect_direct_node_rays_match_the_grid<port::Real>("fig5.nff", 0.15f, {}, true);
}

}  // namespace
}  // namespace lmm
