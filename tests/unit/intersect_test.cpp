// Ray-primitive intersection kernels (kernels/intersect.h) against analytic answers, for every
// number type a path uses: double (reference), float (scalar fallback) and port::Real (the
// SIMD packet). Packets get the same ray broadcast into every lane and every lane is checked,
// so a lane-dependent bug in a batch operation shows. The primitives come from grid_build, so
// their derived constants (sphere radius^2, triangle edges, polygon plane and 2D projection)
// are the ones the renderer uses.
//
// Tolerances: relative 1e-12 for double and 1e-5 for float, of max(|expected|, 1).
#include <gtest/gtest.h>

#include <cmath>
#include <type_traits>

#include "geom/grid_data.h"
#include "kernels/intersect.h"
#include "port.h"
#include "test_support.h"

namespace lmm {
namespace {

using detail::Prim;
using detail::Roots;
using detail::Vec3;
namespace num = detail::num;

template <class Real>
class IntersectTest : public ::testing::Test {
protected:
    using S = num::Scalar<Real>;
    static constexpr int L = num::lanes<Real>;
    static constexpr double tol = std::is_same<S, double>::value ? 1e-12 : 1e-5;
    static constexpr uint32_t all_lanes = L >= 32 ? 0xffffffffu : ((1u << L) - 1u);

    test::SceneBuilder sb;
    test::BuiltGrid bg;
    const detail::GridData<S>* g = nullptr;

    void SetUp() override { sb.material(1.0f); }

    // Builds the scene so far and returns its first primitive.
    const Prim<S>& build() {
        const Precision p =
            std::is_same<S, double>::value ? Precision::f64 : Precision::f32;
        EXPECT_TRUE(test::build_grid(sb.desc(), p, &bg));
        g = &detail::grid_data<S>(bg.grid.data);
        return g->prims[0];
    }

    static Vec3<Real> v(double x, double y, double z) {
        return Vec3<Real>(Vec3<S>(S(x), S(y), S(z)));
    }

    static void expect_near_rel(const Real& got, double want, const char* what) {
        const double bound = tol * std::fmax(std::fabs(want), 1.0);
        for (int k = 0; k < L; ++k)
            EXPECT_NEAR(double(num::lane(got, k)), want, bound) << what << " lane " << k;
    }
    static void expect_mask(const num::Mask<Real>& m, bool want, const char* what) {
        EXPECT_EQ(num::bits(m), want ? all_lanes : 0u) << what;
    }
    Roots<Real> hit(const Prim<S>& p, const Vec3<Real>& o, const Vec3<Real>& d) {
        return detail::intersect(p, g->poly2d, o, d);
    }
};

using RealTypes = ::testing::Types<double, float, port::Real>;
TYPED_TEST_SUITE(IntersectTest, RealTypes);

TYPED_TEST(IntersectTest, SphereHitsFromOutsideAtBothSurfaces) {
    using Self = IntersectTest<TypeParam>;
    this->sb.sphere({1, 2, 3}, 2, 0);
    const auto& p = this->build();
    // Along +z through the centre: the surface is at z = 1 and z = 5, the ray starts at -7.
    auto r = this->hit(p, Self::v(1, 2, -7), Self::v(0, 0, 1));
    Self::expect_mask(r.m0, true, "m0");
    Self::expect_mask(r.m1, true, "m1");
    Self::expect_near_rel(r.t0, 8.0, "t0");
    Self::expect_near_rel(r.t1, 12.0, "t1");
    // Oblique: from the origin towards a sphere at (5,5,5), radius 1: centre distance 5 sqrt 3.
    this->sb = {};
    this->sb.material(1.0f);
    this->sb.sphere({5, 5, 5}, 1, 0);
    const auto& q = this->build();
    const double s = 1.0 / std::sqrt(3.0);
    r = this->hit(q, Self::v(0, 0, 0), Self::v(s, s, s));
    Self::expect_mask(r.m0, true, "oblique m0");
    Self::expect_near_rel(r.t0, 5.0 * std::sqrt(3.0) - 1.0, "oblique t0");
    Self::expect_near_rel(r.t1, 5.0 * std::sqrt(3.0) + 1.0, "oblique t1");
}

TYPED_TEST(IntersectTest, SphereFromInsideHasRootsOnBothSidesOfTheOrigin) {
    using Self = IntersectTest<TypeParam>;
    this->sb.sphere({1, 2, 3}, 2, 0);
    const auto& p = this->build();
    // From a point inside (0.5 off the centre along x), along -x: exit at 1.5, behind at -2.5.
    const auto r = this->hit(p, Self::v(1.5, 2, 3), Self::v(-1, 0, 0));
    Self::expect_mask(r.m0, true, "m0");
    Self::expect_mask(r.m1, true, "m1");
    Self::expect_near_rel(r.t0, -1.5, "t0");
    Self::expect_near_rel(r.t1, 2.5, "t1");
    for (int k = 0; k < Self::L; ++k) {
        EXPECT_LT(num::lane(r.t0, k), 0);
        EXPECT_GT(num::lane(r.t1, k), 0);
    }
}

TYPED_TEST(IntersectTest, SphereMissesAndGrazes) {
    using Self = IntersectTest<TypeParam>;
    this->sb.sphere({1, 2, 3}, 2, 0);
    const auto& p = this->build();
    // Exactly tangent (distance of the line from the centre = radius): one double root.
    auto r = this->hit(p, Self::v(3, 2, -7), Self::v(0, 0, 1));
    Self::expect_mask(r.m0, true, "tangent");
    Self::expect_near_rel(r.t0, 10.0, "tangent t0");
    Self::expect_near_rel(r.t1, 10.0, "tangent t1");
    // 1e-5 of the radius outside: a miss; 1e-5 inside: two roots 2 sqrt(2 R^2 1e-5) apart.
    r = this->hit(p, Self::v(1 + 2 * (1 + 1e-5), 2, -7), Self::v(0, 0, 1));
    Self::expect_mask(r.m0, false, "just outside");
    Self::expect_mask(r.m1, false, "just outside");
    r = this->hit(p, Self::v(1 + 2 * (1 - 1e-5), 2, -7), Self::v(0, 0, 1));
    Self::expect_mask(r.m0, true, "just inside");
    const double c = 2 * (1 - 1e-5), half = std::sqrt(4.0 - c * c);
    Self::expect_near_rel(r.t0, 10.0 - half, "just inside t0");
    Self::expect_near_rel(r.t1, 10.0 + half, "just inside t1");
    // Far off.
    r = this->hit(p, Self::v(10, 2, -7), Self::v(0, 0, 1));
    Self::expect_mask(r.m0, false, "far");
}

TYPED_TEST(IntersectTest, TriangleHitMissParallelAndBehind) {
    using Self = IntersectTest<TypeParam>;
    this->sb.triangle({0, 0, 2}, {1, 0, 2}, {0, 1, 2}, 0);
    const auto& p = this->build();
    auto r = this->hit(p, Self::v(0.25, 0.25, -1), Self::v(0, 0, 1));
    Self::expect_mask(r.m0, true, "inside");
    Self::expect_mask(r.m1, false, "a triangle has one root");
    Self::expect_near_rel(r.t0, 3.0, "t");
    // Oblique ray through (0.2, 0.3, 2) from (0.2 - 3, 0.3 - 4, 2 - 12): distance 13.
    r = this->hit(p, Self::v(0.2 - 3, 0.3 - 4, 2 - 12), Self::v(3.0 / 13, 4.0 / 13, 12.0 / 13));
    Self::expect_mask(r.m0, true, "oblique");
    Self::expect_near_rel(r.t0, 13.0, "oblique t");
    // The root behind the origin is reported with t < 0 (visitors require t > 0).
    r = this->hit(p, Self::v(0.25, 0.25, 5), Self::v(0, 0, 1));
    Self::expect_mask(r.m0, true, "behind");
    Self::expect_near_rel(r.t0, -3.0, "behind t");
    // Beyond the hypotenuse (u + v = 1.2), beyond each leg, and parallel to the plane.
    Self::expect_mask(this->hit(p, Self::v(0.6, 0.6, -1), Self::v(0, 0, 1)).m0, false, "u+v>1");
    Self::expect_mask(this->hit(p, Self::v(-0.1, 0.5, -1), Self::v(0, 0, 1)).m0, false, "u<0");
    Self::expect_mask(this->hit(p, Self::v(0.5, -0.1, -1), Self::v(0, 0, 1)).m0, false, "v<0");
    Self::expect_mask(this->hit(p, Self::v(0.2, 0.2, 2.5), Self::v(1, 0, 0)).m0, false,
                      "parallel");
}

TYPED_TEST(IntersectTest, ConcavePolygonMissesInItsNotch) {
    using Self = IntersectTest<TypeParam>;
    // An L in the plane z = 1: the square [0,2]^2 without its corner [1,2]^2.
    this->sb.polygon({{0, 0, 1}, {2, 0, 1}, {2, 1, 1}, {1, 1, 1}, {1, 2, 1}, {0, 2, 1}}, 0);
    const auto& p = this->build();
    const auto down = Self::v(0, 0, -1);
    for (auto xy : {std::pair<double, double>{0.5, 0.5}, {1.5, 0.5}, {0.5, 1.5}, {0.9, 1.9},
                    {1.9, 0.9}}) {
        const auto r = this->hit(p, Self::v(xy.first, xy.second, 4), down);
        Self::expect_mask(r.m0, true, "in the L");
        Self::expect_mask(r.m1, false, "one root");
        Self::expect_near_rel(r.t0, 3.0, "t");
    }
    // In the notch (inside the bounding square, outside the L), and outside the square.
    for (auto xy : {std::pair<double, double>{1.5, 1.5}, {1.1, 1.1}, {1.9, 1.9}, {1.5, 1.05},
                    {2.5, 0.5}, {-0.5, 1.0}, {0.5, 2.5}}) {
        const auto r = this->hit(p, Self::v(xy.first, xy.second, 4), down);
        Self::expect_mask(r.m0, false, "notch or outside");
    }
    // Parallel to the plane.
    Self::expect_mask(this->hit(p, Self::v(0.5, 0.5, 1.5), Self::v(1, 0, 0)).m0, false,
                      "parallel");
}

// The same L mirrored, notch at the upper left: a point in the notch sees two edge crossings
// to its right (u = 1 and u = 2), so the crossing-number test must really count parity. A
// test that ORs instead of XORs the crossings (xsimd 8.1's AVX-512 batch_bool operator^ does)
// reports it inside.
TYPED_TEST(IntersectTest, ConcavePolygonNotchWithTwoCrossingsMisses) {
    using Self = IntersectTest<TypeParam>;
    this->sb.polygon({{0, 0, 1}, {2, 0, 1}, {2, 2, 1}, {1, 2, 1}, {1, 1, 1}, {0, 1, 1}}, 0);
    const auto& p = this->build();
    const auto down = Self::v(0, 0, -1);
    for (auto xy : {std::pair<double, double>{0.5, 1.5}, {0.1, 1.9}, {0.9, 1.1}}) {
        const auto r = this->hit(p, Self::v(xy.first, xy.second, 4), down);
        Self::expect_mask(r.m0, false, "notch, two crossings to the right");
    }
    for (auto xy : {std::pair<double, double>{0.5, 0.5}, {1.5, 1.5}, {1.5, 0.5}}) {
        const auto r = this->hit(p, Self::v(xy.first, xy.second, 4), down);
        Self::expect_mask(r.m0, true, "in the L");
        Self::expect_near_rel(r.t0, 3.0, "t");
    }
}

TYPED_TEST(IntersectTest, TiltedPolygonHitDistance) {
    using Self = IntersectTest<TypeParam>;
    // A square in the plane y + z = 2 (normal (0,1,1)/sqrt 2), x in [-1,1].
    this->sb.polygon({{-1, 0, 2}, {1, 0, 2}, {1, 2, 0}, {-1, 2, 0}}, 0);
    const auto& p = this->build();
    // From (0.3, 1, 5) along -z: meets y + z = 2 at z = 1, t = 4.
    auto r = this->hit(p, Self::v(0.3, 1, 5), Self::v(0, 0, -1));
    Self::expect_mask(r.m0, true, "tilted hit");
    Self::expect_near_rel(r.t0, 4.0, "tilted t");
    r = this->hit(p, Self::v(1.3, 1, 5), Self::v(0, 0, -1));
    Self::expect_mask(r.m0, false, "beside the square");
}

TYPED_TEST(IntersectTest, BoxEntryExitInsideAndMiss) {
    using Self = IntersectTest<TypeParam>;
    this->sb.box({1, 1, 1}, {2, 3, 4}, 0);
    const auto& p = this->build();
    auto r = this->hit(p, Self::v(0, 2, 2), Self::v(1, 0, 0));
    Self::expect_mask(r.m0, true, "x slab");
    Self::expect_mask(r.m1, true, "x slab exit");
    Self::expect_near_rel(r.t0, 1.0, "x entry");
    Self::expect_near_rel(r.t1, 2.0, "x exit");
    r = this->hit(p, Self::v(1.5, 2, 10), Self::v(0, 0, -1));
    Self::expect_near_rel(r.t0, 6.0, "z entry");
    Self::expect_near_rel(r.t1, 9.0, "z exit");
    // Diagonal through the corner region: from (0, 0, 0) along (1,1,1)/sqrt 3 enters at
    // (1,1,1) (t = sqrt 3) and leaves at x = 2 (t = 2 sqrt 3).
    const double s = 1.0 / std::sqrt(3.0);
    r = this->hit(p, Self::v(0, 0, 0), Self::v(s, s, s));
    Self::expect_mask(r.m0, true, "diagonal");
    Self::expect_near_rel(r.t0, std::sqrt(3.0), "diagonal entry");
    Self::expect_near_rel(r.t1, 2 * std::sqrt(3.0), "diagonal exit");
    // From inside: entry behind the origin.
    r = this->hit(p, Self::v(1.5, 2, 2), Self::v(1, 0, 0));
    Self::expect_mask(r.m0, true, "inside");
    Self::expect_near_rel(r.t0, -0.5, "inside entry");
    Self::expect_near_rel(r.t1, 0.5, "inside exit");
    // Misses: beside the box, and a diagonal that passes its corner.
    Self::expect_mask(this->hit(p, Self::v(0, 5, 2), Self::v(1, 0, 0)).m0, false, "beside");
    Self::expect_mask(this->hit(p, Self::v(0, 0, 5), Self::v(s, s, s)).m0, false, "past corner");
}

}  // namespace
}  // namespace lmm
