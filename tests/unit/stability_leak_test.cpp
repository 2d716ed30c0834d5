// Light leaking and false darkening, held to an independent oracle: in closed rooms, at thin
// walls and concave corners, at a sphere resting on the floor, at objects closer than r, at
// grazing angles and with lights on a surface, on a node or inside a semitransparent sphere,
// both paths must give, at every pixel the oracle is sure of, exactly what SPEC sections 2-3
// prescribe (stability_oracle.h). "Leak" is then measurable: the LMM lights a point only as
// far as the nodes of D(P) are lit, so a point whose every usable node and shadow ray is dark
// stays at the ambient term.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "stability_support.h"

namespace lmm::stability {
namespace {

constexpr double ambient = 0.05;

/// Runs both methods on both paths and holds every decided pixel to the oracle. The oracle
/// must decide most pixels, or the test would say little: at least `min_decided`.
void expect_oracle(Case& c, double min_decided = 0.8) {
    const SceneDesc sc = c.scene.desc();
    for (Path path : {Path::reference, Path::simd}) {
        const char* pn = path == Path::simd ? "simd" : "reference";
        Rendered r;
        ASSERT_TRUE(render_both(sc, path, c.h, c.ki, &r, ambient)) << c.id;
        const OracleCheck k =
            check_against_oracle(c.scene, r, ambient, oracle_tol(r.lmm_prep.grid));
        const double share = double(k.decided) / double(k.pixels);
        EXPECT_GE(share, min_decided) << c.id << " " << pn << ": undecided by reason 1-9: "
                                      << k.why[1] << " " << k.why[2] << " " << k.why[3] << " "
                                      << k.why[4] << " " << k.why[5] << " " << k.why[6] << " "
                                      << k.why[7] << " " << k.why[8] << " " << k.why[9];
        EXPECT_EQ(k.rrta_off, 0u) << c.id << " " << pn << ": RRTA off the oracle at " << k.rrta_off
                                  << " pixels, worst " << k.worst_rrta;
        EXPECT_EQ(k.lmm_off, 0u) << c.id << " " << pn << ": LMM off the oracle at " << k.lmm_off
                                 << " of " << k.decided << " decided pixels, worst "
                                 << k.worst_lmm << "; first: " << k.first_lmm_off;
        EXPECT_EQ(k.fallback_not_rrta, 0u) << c.id << " " << pn;
        // Not vacuous: outside the closed rooms, the decided pixels include soft shadow, where
        // a wrong D(P) would show.
        // Nodes inside closed solids (the thick walls, the spheres, the box) lie within r of
        // decided pixels at their concave corners, where step 3 must drop them: the cases do
        // exercise it (tens of pixels at 80x60).
        if (c.id == "wall_two_r" || c.id == "room_two_r" || c.id == "sphere_on_floor") {
            EXPECT_GT(k.inside_decided, 20u) << c.id << " " << pn;
        }
        if (c.id.rfind("room_", 0) != 0) {
            EXPECT_GT(k.penumbra_decided, 20u) << c.id << " " << pn;
        }
        // Only eye rays shade opaque diffuse scenes, so the counters are per pixel, up to the
        // pixels the oracle left undecided (glass cases spawn more rays and are not counted).
        if (c.id != "light_in_glass") {
            const uint64_t pts = r.lmm.stats.lmm_points, fb = r.lmm.stats.lmm_fallbacks;
            EXPECT_GE(pts, k.lmm_points_decided) << c.id << " " << pn;
            EXPECT_LE(pts, k.lmm_points_decided + k.hit_undecided) << c.id << " " << pn;
            EXPECT_GE(fb, k.fallbacks_decided) << c.id << " " << pn;
            EXPECT_LE(fb, k.fallbacks_decided + k.hit_undecided) << c.id << " " << pn;
        }
    }
}

class OracleCase : public ::testing::TestWithParam<int> {};

TEST_P(OracleCase, BothPathsAgreeWithTheOracle) {
    std::vector<Case> cases = oracle_cases(test_w, test_h);
    Case& c = cases[size_t(GetParam())];
    SCOPED_TRACE(c.id + ": " + c.title);
    // The glass case: eye rays that meet the glass sphere have refracted children; the
    // others (most of the picture) are decided.
    expect_oracle(c, c.id == "light_in_glass" ? 0.6 : 0.8);
}

INSTANTIATE_TEST_SUITE_P(Stability, OracleCase,
                         ::testing::Range(0, int(oracle_cases(2, 2).size())),
                         [](const ::testing::TestParamInfo<int>& i) {
                             return oracle_cases(2, 2)[size_t(i.param)].id;
                         });

// Closed room, lights outside: every node a room point can see is inside the room (or inside a
// wall) and dark, so LMM, like RRTA, must give exactly the ambient term at every pixel, decided
// or not, for walls down to zero thickness. The open room (no ceiling) is the control: there
// the same test sees light.
TEST(StabilityLeak, ClosedRoomIsAmbientEverywhereOpenRoomIsNot) {
    const double walls[] = {0, 3e-5, 0.25 * default_h, 0.75 * default_h * default_ki,
                            2 * default_h * default_ki};
    for (double t : walls)
        for (bool ceiling : {true, false}) {
            Scene s = closed_room(t, ceiling, test_w, test_h);
            const SceneDesc sc = s.desc();
            const float amb = float(ambient * s.mats[0].kd);
            for (Path path : {Path::reference, Path::simd}) {
                Rendered r;
                ASSERT_TRUE(render_both(sc, path, default_h, default_ki, &r, ambient));
                size_t lit_rrta = 0, lit_lmm = 0;
                for (size_t i = 0; i < r.lmm.rgb.size() / 3; ++i) {
                    bool a = false, b = false;
                    for (int k = 0; k < 3; ++k) {
                        const float base = float(double(amb) * s.mats[0].colour[k]);
                        a |= std::fabs(r.rrta.rgb[3 * i + k] - base) > 1e-6f;
                        b |= std::fabs(r.lmm.rgb[3 * i + k] - base) > 1e-6f;
                    }
                    lit_rrta += a, lit_lmm += b;
                }
                const std::string what = "walls " + std::to_string(t) +
                                         (ceiling ? " closed " : " open ") +
                                         (path == Path::simd ? "simd" : "reference");
                if (ceiling) {
                    EXPECT_EQ(lit_rrta, 0u) << what;
                    EXPECT_EQ(lit_lmm, 0u) << what << ": LMM leaks light into a closed room";
                } else {
                    EXPECT_GT(lit_rrta, 100u) << what;
                    EXPECT_GT(lit_lmm, 100u) << what;
                }
            }
        }
}

// A light exactly on a lattice node: the node's segment to the light has length 0 and crosses
// nothing, v = 1 (the oracle's rule); the picture must still agree with the oracle and be finite.
TEST(StabilityLeak, LightExactlyOnANode) {
    Case c{"light_on_node", "light on a lattice node", sphere_on_floor(test_w, test_h)};
    // h = 1/8: the box minimum (-6, 0, -6), r and every node are exact in float and double,
    // so the light sits on the node in both paths.
    c.h = 0.125f;
    // The lattice depends only on the primitives and h, kI: find it, then put the light on the
    // node nearest (1.8, 0.25, -1.4), a stored node 0.25 above the floor beside the sphere.
    Rendered probe;
    ASSERT_TRUE(render_both(c.scene.desc(), Path::simd, c.h, c.ki, &probe, ambient));
    const oracle::Lattice L = oracle::lattice_of(probe.lmm_prep.grid, probe.lmm_prep.mesh);
    const oracle::V3 want{1.8, 0.25, -1.4};
    oracle::V3 node;
    for (int k = 0; k < 3; ++k)
        node[k] = L.origin[k] + L.h * std::round((want[k] - L.origin[k]) / L.h);
    c.scene.lights.clear();
    c.scene.light(node);
    c.scene.light({-4, 6, 2.5}, {0.5, 0.5, 0.5});
    ASSERT_EQ(double(c.scene.lights[0].position.y), node.y);  // exactly representable here
    expect_oracle(c, 0.7);
}

// The camera inside a semitransparent sphere (T = 0.5, ior = 1, no diffuse or specular term):
// every eye ray leaves the sphere unbent with weight T, so the picture is T times the picture
// without the sphere, in both methods and both paths. The sphere moves the bounding box's
// maximum only, so the lattice nodes (from the minimum) are the same; the spawn offset grows
// with the diagonal (by 6 %), so shadow borders may move by a sub-pixel amount: the bound is the
// 3x3-neighbourhood range of the scaled picture without the sphere.
TEST(StabilityLeak, CameraInsideASemitransparentSphere) {
    Scene without = sphere_on_floor(test_w, test_h);
    Scene with = without;
    const uint32_t glass = with.mat(0, {1, 1, 1}, 0.5, 1.0, 0);
    with.ball(oracle::v3(with.camera.from), 0.5, glass);
    for (Path path : {Path::reference, Path::simd}) {
        Rendered a, b;
        ASSERT_TRUE(render_both(without.desc(), path, default_h, default_ki, &a, ambient));
        ASSERT_TRUE(render_both(with.desc(), path, default_h, default_ki, &b, ambient));
        for (int m = 0; m < 2; ++m) {
            std::vector<float> half = m ? a.lmm.rgb : a.rrta.rgb;
            for (float& v : half) v *= 0.5f;
            const std::vector<float>& got = m ? b.lmm.rgb : b.rrta.rgb;
            size_t close = 0;
            for (size_t i = 0; i < got.size(); ++i) close += std::fabs(got[i] - half[i]) <= 1e-5f;
            const char* what = m ? "LMM" : "RRTA";
            EXPECT_EQ(outside_neighbourhood(got, half, int(test_w), int(test_h)), 0u)
                << what << (path == Path::simd ? " simd" : " reference");
            EXPECT_GT(double(close), 0.99 * double(got.size())) << what;
        }
        EXPECT_EQ(b.rrta.stats.refract_rays, uint64_t(test_w) * test_h);
    }
}

}  // namespace
}  // namespace lmm::stability
