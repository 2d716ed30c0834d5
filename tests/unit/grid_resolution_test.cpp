// Grid resolution choice (lib/src/build/grid_build.cpp): the automatic cost model and the
// fixed cells_per_primitive override. The size query and the build choose the resolution
// without memory and must agree; on the "teapot in a stadium" scene balls.nff (7381 small
// spheres in a 1.3-unit sphereflake on a 24 x 24 floor) the automatic grid must be finer than
// the old fixed k = 4 (82 x 82 x 5, longest cell list 178 spheres).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "geom/grid_data.h"
#include "lmm/grid.h"
#include "nff_reader.h"
#include "test_support.h"

namespace lmm {
namespace {

struct GridStats {
    uint64_t cells = 0;
    uint32_t max_list = 0, occupied = 0;
};

template <class S>
GridStats stats_of(const Grid& g) {
    const detail::GridData<S>& d = detail::grid_data<S>(g.data);
    GridStats r;
    r.cells = uint64_t(g.resolution[0]) * g.resolution[1] * g.resolution[2];
    for (uint64_t c = 0; c < r.cells; ++c) {
        const uint32_t n = d.cell_start[c + 1] - d.cell_start[c];
        r.max_list = std::max(r.max_list, n);
        r.occupied += n > 0;
    }
    EXPECT_EQ(d.cell_start[r.cells], g.item_count);
    return r;
}

GridStats stats_of(const Grid& g) {
    return g.precision == Precision::f64 ? stats_of<double>(g) : stats_of<float>(g);
}

/// Size query, then a build into exactly that many bytes (and a failed one into one less).
::testing::AssertionResult query_and_build(const SceneDesc& s, const GridParams& gp,
                                           test::BuiltGrid* out, size_t* queried) {
    Diagnostic d;
    size_t n = 0, again = 0;
    if (grid_required_bytes(s, gp, &n, &d) != Status::ok)
        return ::testing::AssertionFailure() << "grid_required_bytes: " << d.message;
    if (grid_required_bytes(s, gp, &again, &d) != Status::ok || again != n)
        return ::testing::AssertionFailure() << "size query not deterministic: " << n << " vs "
                                             << again;
    {
        test::CanaryBuffer small(n - 1);
        Grid g;
        if (grid_build(s, gp, small.data(), n - 1, &g, &d) != Status::buffer_too_small ||
            d.bytes_needed != n || !small.tail_intact())
            return ::testing::AssertionFailure() << "build into n - 1 bytes did not fail cleanly";
    }
    test::CanaryBuffer buf(n);
    Grid g;
    if (grid_build(s, gp, buf.data(), n, &g, &d) != Status::ok)
        return ::testing::AssertionFailure() << "grid_build: " << d.message;
    if (!buf.tail_intact()) return ::testing::AssertionFailure() << "wrote past the size query";
    if (g.bytes != n)
        return ::testing::AssertionFailure() << "grid uses " << g.bytes << " bytes, query said " << n;
    // Keep a copy that outlives the canary buffer (the grid points into its memory).
    void* mem = test::align_in(out->raw, n);
    if (grid_build(s, gp, mem, n, &out->grid, &d) != Status::ok)
        return ::testing::AssertionFailure() << "second grid_build: " << d.message;
    for (int k = 0; k < 3; ++k)
        if (out->grid.resolution[k] != g.resolution[k])
            return ::testing::AssertionFailure() << "two builds chose different resolutions";
    *queried = n;
    return ::testing::AssertionSuccess();
}

GridParams params(Precision p, float k) {
    GridParams gp;
    gp.precision = p;
    gp.cells_per_primitive = k;
    return gp;
}

TEST(GridResolution, DefaultIsAutomatic) { EXPECT_EQ(GridParams{}.cells_per_primitive, 0.0f); }

TEST(GridResolution, AutomaticIsAFixedCandidateAndSizeQueryAgrees) {
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene("balls.nff", &nff));
    const SceneDesc s = nff.desc();
    for (Precision prec : {Precision::f32, Precision::f64}) {
        test::BuiltGrid automatic;
        size_t n_auto = 0;
        ASSERT_TRUE(query_and_build(s, params(prec, 0), &automatic, &n_auto));
        // The automatic grid is one of the candidates k = 1/8 .. 64: a fixed grid of that k
        // has the same resolution and needs the same bytes to the byte.
        bool found = false;
        for (int e = -3; e <= 6 && !found; ++e) {
            test::BuiltGrid fixed;
            size_t n_fixed = 0;
            ASSERT_TRUE(query_and_build(s, params(prec, std::ldexp(1.0f, e)), &fixed, &n_fixed));
            if (std::equal(fixed.grid.resolution, fixed.grid.resolution + 3,
                           automatic.grid.resolution)) {
                found = true;
                EXPECT_EQ(n_fixed, n_auto);
                EXPECT_EQ(fixed.grid.item_count, automatic.grid.item_count);
            }
        }
        EXPECT_TRUE(found) << "automatic resolution " << automatic.grid.resolution[0] << "x"
                           << automatic.grid.resolution[1] << "x" << automatic.grid.resolution[2];
    }
}

TEST(GridResolution, BallsAutomaticIsFinerThanTheOldFixedHeuristic) {
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene("balls.nff", &nff));
    const SceneDesc s = nff.desc();
    for (Precision prec : {Precision::f32, Precision::f64}) {
        test::BuiltGrid old_k4, automatic;
        size_t n = 0;
        ASSERT_TRUE(query_and_build(s, params(prec, 4), &old_k4, &n));
        ASSERT_TRUE(query_and_build(s, params(prec, 0), &automatic, &n));
        const GridStats a = stats_of(old_k4.grid), b = stats_of(automatic.grid);
        std::printf("balls %s: k=4 %ux%ux%u max list %u; automatic %ux%ux%u max list %u\n",
                    prec == Precision::f32 ? "f32" : "f64", old_k4.grid.resolution[0],
                    old_k4.grid.resolution[1], old_k4.grid.resolution[2], a.max_list,
                    automatic.grid.resolution[0], automatic.grid.resolution[1],
                    automatic.grid.resolution[2], b.max_list);
        // The old heuristic: 82 x 82 x 5 cells, up to 178 spheres in a cell of the flake.
        EXPECT_EQ(old_k4.grid.resolution[0], 82u);
        EXPECT_EQ(old_k4.grid.resolution[2], 5u);
        EXPECT_EQ(a.max_list, 178u);
        for (int k = 0; k < 3; ++k)
            EXPECT_GT(automatic.grid.resolution[k], old_k4.grid.resolution[k]) << "axis " << k;
        // Measured: 112 (f32, 103 x 103 x 6, k = 8) and 84 (f64, 129 x 129 x 8, k = 16). The
        // cost model's calibrated optimum for balls is k = 8 .. 64, whose longest lists are
        // 112 .. 41; any of them stays below 128, while k <= 4 has 178 or more.
        EXPECT_LT(b.max_list, 128u);
        EXPECT_GT(b.occupied, a.occupied);
    }
}

TEST(GridResolution, OverrideFixesTheResolution) {
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene("balls.nff", &nff));
    const SceneDesc s = nff.desc();
    uint64_t prev_cells = 0;
    for (float k : {0.125f, 1.0f, 4.0f, 32.0f}) {
        test::BuiltGrid g;
        size_t n = 0;
        ASSERT_TRUE(query_and_build(s, params(Precision::f32, k), &g, &n)) << "k " << k;
        const uint64_t cells =
            uint64_t(g.grid.resolution[0]) * g.grid.resolution[1] * g.grid.resolution[2];
        EXPECT_GT(cells, prev_cells) << "k " << k;  // more cells per primitive, more cells
        prev_cells = cells;
    }
    // max_resolution still clamps a fixed k, and bad values are refused.
    GridParams gp = params(Precision::f32, 64);
    gp.max_resolution = 16;
    test::BuiltGrid g;
    size_t n = 0;
    ASSERT_TRUE(query_and_build(s, gp, &g, &n));
    EXPECT_EQ(g.grid.resolution[0], 16u);
    for (float bad : {-1.0f, 2000.0f, std::nanf("")}) {
        Diagnostic d;
        EXPECT_EQ(grid_required_bytes(s, params(Precision::f32, bad), &n, &d),
                  Status::invalid_argument)
            << bad;
    }
}

TEST(GridResolution, FlatAndTinyScenesBuild) {
    for (Precision prec : {Precision::f32, Precision::f64}) {
        for (float k : {0.0f, 4.0f}) {
            test::SceneBuilder sb;
            const uint32_t m = sb.material(0.8f);
            sb.polygon({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, m);
            sb.light({0, 0, 5});
            test::BuiltGrid g;
            size_t n = 0;
            ASSERT_TRUE(query_and_build(sb.desc(), params(prec, k), &g, &n)) << "k " << k;
            EXPECT_EQ(g.grid.primitive_count, 1u);
            EXPECT_GE(g.grid.item_count, 1u);
            for (int a = 0; a < 3; ++a) EXPECT_GE(g.grid.resolution[a], 1u);
            EXPECT_EQ(g.grid.resolution[2], 1u);  // the slab of a flat scene is one cell thick
            // One sphere and a thin triangle: one-primitive and degenerate-axis cases.
            test::SceneBuilder one;
            const uint32_t m1 = one.material(0.8f);
            one.sphere({0, 0, 0}, 1, m1);
            one.triangle({0, 0, 0}, {1, 0, 0}, {0, 1e-4f, 0}, m1);
            one.light({0, 0, 5});
            ASSERT_TRUE(query_and_build(one.desc(), params(prec, k), &g, &n)) << "k " << k;
            EXPECT_EQ(g.grid.primitive_count, 2u);
        }
    }
}

}  // namespace
}  // namespace lmm
