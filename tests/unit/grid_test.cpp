// The uniform grid and its DDA traversal (build/grid_build.cpp, kernels/grid_traverse.h) give
// the same answers as testing every primitive: closest hit (same primitive, same t), any hit,
// and transmittance, on random rays through a random scene of spheres and triangles. The grid
// only decides which primitives a ray meets and in which order, and the brute force uses the
// very same intersect() calls, so the answers must agree exactly, not within a tolerance.
//
// Transmittance: the materials have T in {0, 1/2, 1/4}, so the product over the crossings is a
// power of two and exact in any order; equality then proves each crossing is counted exactly
// once (a sphere crossed straight through counts twice, a primitive listed in many cells
// once). A second scene with T = 0.7 and 0.3 checks the general product to 1e-12 (double).
//
// The size query is checked with exactly N bytes and N - 1, misaligned memory is rejected, and
// the build writes nothing past N bytes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "geom/grid_data.h"
#include "kernels/grid_traverse.h"
#include "port.h"
#include "test_support.h"

namespace lmm {
namespace {

using detail::Vec3;
namespace num = detail::num;

// 250 spheres and 250 triangles in [-10, 10]^3, materials T = 0 (opaque), 1/2, 1/4, or with
// `general_t` T = 0, 0.7, 0.3.
test::SceneBuilder random_scene(uint32_t seed, bool general_t) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> pos(-10.0f, 10.0f), rad(0.2f, 1.5f), edge(-1.5f, 1.5f);
    test::SceneBuilder sb;
    sb.material(1.0f, 0, 0);
    sb.material(1.0f, 0, general_t ? 0.7f : 0.5f, 1.5f);
    sb.material(1.0f, 0, general_t ? 0.3f : 0.25f, 1.3f);
    std::uniform_int_distribution<uint32_t> mat(0, 2);
    for (int i = 0; i < 250; ++i) sb.sphere({pos(rng), pos(rng), pos(rng)}, rad(rng), mat(rng));
    for (int i = 0; i < 250; ++i) {
        const Float3 a{pos(rng), pos(rng), pos(rng)};
        const Float3 b{a.x + edge(rng), a.y + edge(rng), a.z + edge(rng)};
        const Float3 c{a.x + edge(rng), a.y + edge(rng), a.z + edge(rng)};
        sb.triangle(a, b, c, mat(rng));
    }
    sb.light({0, 20, 0});
    return sb;
}

template <class S>
struct Ray {
    Vec3<S> o, d;
    S t_max;  // segment length for occluded / transmittance
};

// Origins in [-12, 12]^3 (inside and outside the grid), uniform directions, segment lengths in
// (0, 30).
template <class S>
std::vector<Ray<S>> random_rays(uint32_t seed, int count) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> pos(-12.0, 12.0), len(0.0, 30.0);
    std::normal_distribution<double> gauss;
    std::vector<Ray<S>> rays;
    for (int i = 0; i < count; ++i) {
        double dx, dy, dz, l;
        do {
            dx = gauss(rng), dy = gauss(rng), dz = gauss(rng);
            l = std::sqrt(dx * dx + dy * dy + dz * dz);
        } while (l < 1e-3);
        Ray<S> r;
        r.o = {S(pos(rng)), S(pos(rng)), S(pos(rng))};
        r.d = {S(dx / l), S(dy / l), S(dz / l)};
        r.t_max = S(len(rng));
        rays.push_back(r);
    }
    return rays;
}

template <class S>
struct Brute {
    S t = std::numeric_limits<S>::max();
    int prim = -1;
    bool blocked = false;
    S transmit = 1;
    int crossings = 0;
};

// Every primitive, every root: the definitions the visitors implement.
template <class S>
Brute<S> brute_force(const detail::GridData<S>& g, const Ray<S>& r) {
    Brute<S> b;
    for (uint32_t i = 0; i < g.prim_count; ++i) {
        const detail::Roots<S> rt = detail::intersect(g.prims[i], g.poly2d, r.o, r.d);
        const S ts[2] = {rt.t0, rt.t1};
        const bool ms[2] = {rt.m0, rt.m1};
        for (int k = 0; k < 2; ++k) {
            if (!ms[k] || !(ts[k] > 0)) continue;
            if (ts[k] < b.t) b.t = ts[k], b.prim = int(i);
            if (ts[k] < r.t_max) {
                b.blocked = true;
                b.transmit *= g.prims[i].transmit;
                ++b.crossings;
            }
        }
    }
    return b;
}

template <class S>
void check_against_brute_force(Precision prec, bool general_t) {
    const test::SceneBuilder sb = random_scene(12345, general_t);
    test::BuiltGrid bg;
    ASSERT_TRUE(test::build_grid(sb.desc(), prec, &bg));
    const auto& g = detail::grid_data<S>(bg.grid.data);
    ASSERT_EQ(g.prim_count, 500u);
    const auto rays = random_rays<S>(777, 2000);
    int hits = 0, multi = 0, partial = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        const Ray<S>& r = rays[i];
        const Brute<S> b = brute_force(g, r);
        const auto h = detail::closest_hit<S>(g, r.o, r.d, num::infinity<S>(), true);
        ASSERT_EQ(int(h.prim), b.prim) << "ray " << i;
        if (b.prim >= 0) {
            ASSERT_EQ(h.t, b.t) << "ray " << i;
            ++hits;
        }
        ASSERT_EQ(detail::occluded<S>(g, r.o, r.d, r.t_max, true), b.blocked) << "ray " << i;
        const S v = detail::transmittance<S>(g, r.o, r.d, r.t_max, true);
        if (general_t)
            ASSERT_NEAR(double(v), double(b.transmit), sizeof(S) == 8 ? 1e-12 : 1e-5)
                << "ray " << i;
        else
            ASSERT_EQ(v, b.transmit) << "ray " << i << ", " << b.crossings << " crossings";
        multi += b.crossings >= 2 && b.transmit > 0;
        partial += b.transmit > 0 && b.transmit < 1;
    }
    // The random scene must exercise what the test claims to check.
    EXPECT_GT(hits, 600);
    EXPECT_GT(multi, 50);
    EXPECT_GT(partial, 200);
}

TEST(GridTraversal, MatchesBruteForceDouble) { check_against_brute_force<double>(Precision::f64, false); }
TEST(GridTraversal, MatchesBruteForceFloat) { check_against_brute_force<float>(Precision::f32, false); }
TEST(GridTraversal, GeneralTransmittanceDouble) {
    check_against_brute_force<double>(Precision::f64, true);
}

// A sphere crossed straight through multiplies T twice; a grazing-free segment ending inside
// it only once.
TEST(GridTraversal, SphereThroughCountsTwiceEndingInsideOnce) {
    test::SceneBuilder sb;
    sb.material(1.0f, 0, 0.5f, 1.5f);
    sb.sphere({0, 0, 0}, 1, 0);
    sb.light({0, 5, 0});
    test::BuiltGrid bg;
    ASSERT_TRUE(test::build_grid(sb.desc(), Precision::f64, &bg));
    const auto& g = detail::grid_data<double>(bg.grid.data);
    const Vec3<double> o(0.1, 0.2, -5), d(0, 0, 1);
    EXPECT_EQ(detail::transmittance<double>(g, o, d, 10.0, true), 0.25);
    EXPECT_EQ(detail::transmittance<double>(g, o, d, 5.0, true), 0.5);
    EXPECT_EQ(detail::transmittance<double>(g, o, d, 3.0, true), 1.0);
}

// A segment from outside the grid that enters it through a polygon lying on the scene's
// bounding box (fig1's table faces) is blocked by that polygon: its root and the grid entry
// round apart, and the walk must still count it (light-mesh nodes lie outside the grid,
// within r of such faces). Origins on a lattice 0.15 in front of the face z = -5, segments
// to the light, as scalars and as packets.
template <class Real>
void check_entry_face_crossings(Precision prec) {
    using S = num::Scalar<Real>;
    constexpr int L = num::lanes<Real>;
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene("fig1.nff", &nff));
    const SceneDesc scene = nff.desc();
    test::BuiltGrid bg;
    ASSERT_TRUE(test::build_grid(scene, prec, &bg));
    const auto& g = detail::grid_data<S>(bg.grid.data);
    const Vec3<S> light(S(-7), S(8), S(1));
    int blocked = 0, rays = 0;
    for (int j = 0; j < 10; ++j)
        for (int i0 = 0; i0 < 80; i0 += L) {
            alignas(64) S ox[L], oy[L], oz[L], got[L];
            std::vector<Ray<S>> lane(L);
            for (int k = 0; k < L; ++k) {
                Ray<S>& r = lane[size_t(k)];
                r.o = Vec3<S>(S(-6) + S(0.15) * S(1 + i0 + k), S(-0.05) * S(j), S(-5.15));
                const Vec3<S> to = light - r.o;
                r.t_max = detail::length(to);
                r.d = to * (S(1) / r.t_max);
                ox[k] = r.o.x, oy[k] = r.o.y, oz[k] = r.o.z;
            }
            const Vec3<Real> o(num::load<Real>(ox), num::load<Real>(oy), num::load<Real>(oz));
            const Vec3<Real> to = Vec3<Real>(light) - o;
            const Real dist = detail::length(to);
            const Vec3<Real> d = to * (num::constant<Real>(1.0) / dist);
            num::store(detail::transmittance<Real>(g, o, d, dist, num::Mask<Real>(true)), got);
            for (int k = 0; k < L; ++k) {
                const Ray<S>& r = lane[size_t(k)];
                const Brute<S> b = brute_force(g, r);
                ASSERT_EQ(got[k], b.transmit)
                    << "origin (" << r.o.x << ", " << r.o.y << ", " << r.o.z << "), "
                    << b.crossings << " crossings";
                blocked += b.transmit == S(0), ++rays;
            }
        }
    EXPECT_GT(blocked, rays / 4);
}

TEST(GridTraversal, CountsCrossingsOnTheEntryFace) {
    check_entry_face_crossings<double>(Precision::f64);
    check_entry_face_crossings<float>(Precision::f32);
    check_entry_face_crossings<port::Real>(Precision::f32);
}

// Packets of port::Real lanes give, lane by lane, what the scalar float traversal gives, for
// incoherent packets (every lane its own random ray) and coherent ones (one origin, a narrow
// cone of directions, which share cells), with some lanes masked off.
TEST(GridTraversal, PacketsMatchScalarLaneByLane) {
    using Real = port::Real;
    constexpr int L = num::lanes<Real>;
    const test::SceneBuilder sb = random_scene(4242, false);
    test::BuiltGrid bg;
    ASSERT_TRUE(test::build_grid(sb.desc(), Precision::f32, &bg));
    const auto& g = detail::grid_data<float>(bg.grid.data);
    auto rays = random_rays<float>(99, 2000);
    // Every other packet coherent: origin of its first ray, directions within ~0.05 rad.
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> jit(-0.05f, 0.05f);
    for (size_t p = 0; p + L <= rays.size(); p += 2 * L)
        for (int k = 1; k < L; ++k) {
            Ray<float>& r = rays[p + size_t(k)];
            r.o = rays[p].o;
            r.d = detail::normalize(rays[p].d + Vec3<float>(jit(rng), jit(rng), jit(rng)));
        }
    int mismatches = 0, masked_checked = 0, t_differs = 0;
    for (size_t p = 0; p + L <= rays.size(); p += L) {
        alignas(64) float ox[L], oy[L], oz[L], dx[L], dy[L], dz[L], tm[L], on[L];
        for (int k = 0; k < L; ++k) {
            const Ray<float>& r = rays[p + size_t(k)];
            ox[k] = r.o.x, oy[k] = r.o.y, oz[k] = r.o.z;
            dx[k] = r.d.x, dy[k] = r.d.y, dz[k] = r.d.z, tm[k] = r.t_max;
            on[k] = (p / L) % 3 == 2 && k % 4 == 1 ? 0.0f : 1.0f;  // some packets lose lanes
        }
        const Vec3<Real> o(num::load<Real>(ox), num::load<Real>(oy), num::load<Real>(oz));
        const Vec3<Real> d(num::load<Real>(dx), num::load<Real>(dy), num::load<Real>(dz));
        const Real t_max = num::load<Real>(tm);
        const num::Mask<Real> valid = num::load<Real>(on) > Real(0.0f);
        const auto h = detail::closest_hit<Real>(g, o, d, num::infinity<Real>(), valid);
        const uint32_t occ = num::bits(detail::occluded<Real>(g, o, d, t_max, valid));
        const Real v = detail::transmittance<Real>(g, o, d, t_max, valid);
        for (int k = 0; k < L; ++k) {
            const Ray<float>& r = rays[p + size_t(k)];
            if (on[k] == 0.0f) {
                // A masked-off lane is never touched.
                EXPECT_EQ(num::lane(h.prim, k), -1.0f);
                EXPECT_EQ((occ >> k) & 1, 0u);
                EXPECT_EQ(num::lane(v, k), 1.0f);
                ++masked_checked;
                continue;
            }
            const auto sh = detail::closest_hit<float>(g, r.o, r.d, num::infinity<float>(), true);
            const bool so = detail::occluded<float>(g, r.o, r.d, r.t_max, true);
            const float sv = detail::transmittance<float>(g, r.o, r.d, r.t_max, true);
            // The primitive, occlusion and the (power-of-two) transmittance agree exactly. The
            // distance may differ in its last bits: GCC's C++ default -ffp-contract=fast fuses
            // a * b + c into FMA differently in the scalar and the packet instantiation (with
            // -ffp-contract=off every lane is bit-identical), so t is held to the float
            // tolerance of intersect_test (1e-5 relative).
            const float tp = num::lane(h.t, k);
            const bool same = num::lane(h.prim, k) == sh.prim &&
                              std::fabs(tp - sh.t) <= 1e-5f * std::fmax(std::fabs(sh.t), 1.0f) &&
                              bool((occ >> k) & 1) == so && num::lane(v, k) == sv;
            mismatches += !same;
            t_differs += tp != sh.t;
            EXPECT_EQ(num::lane(h.prim, k), sh.prim) << "ray " << p + size_t(k);
            EXPECT_NEAR(tp, sh.t, 1e-5f * std::fmax(std::fabs(sh.t), 1.0f)) << "ray " << p + size_t(k);
            EXPECT_EQ(bool((occ >> k) & 1), so) << "ray " << p + size_t(k);
            EXPECT_EQ(num::lane(v, k), sv) << "ray " << p + size_t(k);
        }
        ASSERT_LT(mismatches, 10) << "stopping after many mismatches";
    }
    EXPECT_GT(masked_checked, 0);
    std::printf("packet vs scalar: %d lanes with t differing in the last bits\n", t_differs);
}

TEST(GridBuild, SizeQueryIsExactAndTheTailUntouched) {
    const test::SceneBuilder sb = random_scene(1, false);
    const SceneDesc s = sb.desc();
    for (Precision prec : {Precision::f64, Precision::f32}) {
        GridParams gp;
        gp.precision = prec;
        size_t n = 0;
        Diagnostic d;
        ASSERT_EQ(grid_required_bytes(s, gp, &n, &d), Status::ok) << d.message;
        ASSERT_GT(n, 0u);
        {
            test::CanaryBuffer buf(n - 1);
            Grid g;
            Diagnostic dd;
            EXPECT_EQ(grid_build(s, gp, buf.data(), n - 1, &g, &dd), Status::buffer_too_small);
            EXPECT_EQ(dd.status, Status::buffer_too_small);
            EXPECT_EQ(dd.bytes_needed, n);
            EXPECT_STRNE(dd.message, "");
            EXPECT_TRUE(buf.tail_intact());
        }
        {
            // Misaligned by 8 bytes (aligned enough for every scalar, not for the library).
            test::CanaryBuffer buf(n + 8);
            Grid g;
            Diagnostic dd;
            EXPECT_EQ(grid_build(s, gp, buf.data() + 8, n, &g, &dd), Status::misaligned);
            EXPECT_STRNE(dd.message, "");
        }
        test::CanaryBuffer buf(n);
        Grid g;
        ASSERT_EQ(grid_build(s, gp, buf.data(), n, &g, &d), Status::ok) << d.message;
        EXPECT_TRUE(buf.tail_intact()) << "grid_build wrote past the " << n << " bytes it asked for";
        EXPECT_EQ(g.bytes, n);
        EXPECT_EQ(g.primitive_count, 500u);
        EXPECT_EQ(g.precision, prec);
        EXPECT_EQ(g.data, static_cast<const void*>(buf.data()));
    }
}

}  // namespace
}  // namespace lmm
