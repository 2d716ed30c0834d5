// Scene scale from 1e-3 to 1e4 units and scenes 1e4 away from the origin, in every path and
// both methods. (a) A lit floor with nothing above it is the exact analytic radiance at every
// pixel (no acne, no holes): the oracle's unshadowed value, at every scale and off centre.
// (b) The sphere-on-floor scene, scaled about the origin (h with it), equals the unscaled
// picture up to sub-pixel shifts: every 8-bit channel lies within the range of the unscaled
// picture's 3x3 neighbourhood, widened by one code (a speckle of acne, a hole or a lost shadow
// lies outside it). (c) Moved 1e4 away, the scene is not quite the same scene: its float
// coordinates are rounded to 2^-10 (up to 4.9e-4 off). RRTA's shadow borders move by a
// sub-pixel amount, so (b)'s bound holds for RRTA everywhere; LMM's node classes (within r,
// in front by eps, outside the eps shell) can flip for nodes that close to a class border, so
// for LMM the bound is asserted on the pixels the oracle decides with a tolerance of 1e-3 (two
// such roundings). (d) A scene 1e-3 units across 1e4 from the origin (12 float ulps across)
// renders finite pixels.
#include <gtest/gtest.h>

#include <cmath>

#include "stability_support.h"

namespace lmm::stability {
namespace {

constexpr double ambient = 0.05;

struct Placement {
    double scale;
    oracle::V3 shift;
    const char* name;
};
const Placement placements[] = {
    {1e-3, {0, 0, 0}, "scale_1e-3"},   {1e-2, {0, 0, 0}, "scale_1e-2"},
    {1e-1, {0, 0, 0}, "scale_1e-1"},   {10, {0, 0, 0}, "scale_10"},
    {1e2, {0, 0, 0}, "scale_1e2"},     {1e3, {0, 0, 0}, "scale_1e3"},
    {1e4, {0, 0, 0}, "scale_1e4"},     {1, {1e4, 0, 0}, "offset_x_1e4"},
    {1, {1e4, 1e4, 1e4}, "offset_xyz_1e4"}};

bool centred(const Placement& p) { return p.shift.x == 0 && p.shift.y == 0 && p.shift.z == 0; }

/// Radiance tolerance of the analytic check. Centred, the float path's relative errors do not
/// depend on the scale (everything, the camera too, is scaled): radiance_tol. Off centre the
/// hit point is known to a few float ulps of the coordinates' magnitude M, which moves n.l by
/// about that over the light distance D: 8 * 2^-23 * M / D (the 8 covers the hit distance's
/// rounding along the ray).
double analytic_tol(const Placement& p, double light_distance) {
    const double M = std::max({std::fabs(p.shift.x), std::fabs(p.shift.y), std::fabs(p.shift.z)});
    return radiance_tol + 8.0 * std::ldexp(1.0, -23) * M / (light_distance * p.scale);
}

TEST(StabilityScale, LitFloorIsAnalyticAtEveryScale) {
    Scene base = floor_scene(64, 48);
    base.blocks[0] = {{-40, 0, -40}, {40, 0, 40}, 0};  // fills the view
    base.light({2, 10, -1});
    base.background = {1, 0, 1};
    for (const Placement& pl : placements) {
        Scene s = oracle::transformed(base, pl.scale, pl.shift);
        const SceneDesc sc = s.desc();
        const float h = float(0.5 * pl.scale);
        for (Path path : {Path::reference, Path::simd}) {
            Rendered r;
            ASSERT_TRUE(render_both(sc, path, h, 2.0f, &r, ambient)) << pl.name;
            const oracle::Lattice L = oracle::lattice_of(r.lmm_prep.grid, r.lmm_prep.mesh);
            const auto px = oracle::evaluate(s, L, ambient, oracle_tol(r.lmm_prep.grid));
            const double tol = analytic_tol(pl, 9.0);
            size_t off[2] = {0, 0}, holes = 0;
            double worst[2] = {0, 0};
            for (size_t i = 0; i < px.size(); ++i) {
                if (!px[i].hit) continue;
                const float* got[2] = {&r.rrta.rgb[3 * i], &r.lmm.rgb[3 * i]};
                for (int m = 0; m < 2; ++m) {
                    bool bad = false;
                    for (int k = 0; k < 3; ++k) {
                        const double e = std::fabs(double(got[m][k]) - double(px[i].lit[k]));
                        worst[m] = std::max(worst[m], e);
                        bad |= !(e <= tol);
                    }
                    off[m] += bad;
                }
                holes += got[0][0] == 1.0f && got[0][1] == 0.0f;  // background seen
            }
            const std::string what = std::string(pl.name) + (path == Path::simd ? " simd" : " reference");
            EXPECT_EQ(holes, 0u) << what;
            EXPECT_EQ(off[0], 0u) << what << " RRTA, worst " << worst[0] << " tol " << tol;
            EXPECT_EQ(off[1], 0u) << what << " LMM, worst " << worst[1] << " tol " << tol;
            EXPECT_EQ(r.lmm.stats.lmm_fallbacks, 0u) << what;
        }
    }
}

TEST(StabilityScale, ScaledSceneIsTheUnscaledPicture) {
    const Scene base = sphere_on_floor(64, 48);
    for (Path path : {Path::reference, Path::simd}) {
        Rendered ref;
        Scene s0 = base;
        ASSERT_TRUE(render_both(s0.desc(), path, default_h, default_ki, &ref, ambient));
        // Pixels whose LMM value could change if the geometry moved by 1e-3 (oracle with that
        // tolerance, on the unmoved scene).
        const oracle::Lattice L = oracle::lattice_of(ref.lmm_prep.grid, ref.lmm_prep.mesh);
        const auto px = oracle::evaluate(base, L, ambient, 1e-3);
        std::vector<char> fragile(px.size());
        for (size_t i = 0; i < px.size(); ++i) fragile[i] = !px[i].decided;
        for (const Placement& pl : placements) {
            Scene s = oracle::transformed(base, pl.scale, pl.shift);
            Rendered r;
            ASSERT_TRUE(render_both(s.desc(), path, float(default_h * pl.scale), default_ki, &r,
                                    ambient));
            const std::string what = std::string(pl.name) + (path == Path::simd ? " simd" : " reference");
            EXPECT_EQ(outside_neighbourhood(r.rrta.rgb, ref.rrta.rgb, 64, 48), 0u) << what << " RRTA";
            EXPECT_EQ(outside_neighbourhood(r.lmm.rgb, ref.lmm.rgb, 64, 48,
                                            centred(pl) ? nullptr : &fragile),
                      0u)
                << what << " LMM";
        }
    }
}

TEST(StabilityScale, TinySceneFarFromTheOriginRendersFinite) {
    Scene s = oracle::transformed(sphere_on_floor(32, 24), 1e-3, {1e4, 0, 0});
    const SceneDesc sc = s.desc();
    for (Path path : {Path::reference, Path::simd}) {
        Rendered r;
        ASSERT_TRUE(render_both(sc, path, float(default_h * 1e-3), default_ki, &r, ambient));
        size_t bad = 0;
        for (const auto* f : {&r.rrta, &r.lmm})
            for (float v : f->rgb) bad += !std::isfinite(v);
        EXPECT_EQ(bad, 0u) << (path == Path::simd ? "simd" : "reference");
    }
}

}  // namespace
}  // namespace lmm::stability
