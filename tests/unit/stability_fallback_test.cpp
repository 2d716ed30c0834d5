// The m = 0 fallback (SPEC section 3: no node in D(P), shadow rays instead), swept over h and
// kI on the sphere-on-floor scene: where the oracle finds D(P) empty, both paths must give
// exactly RRTA's value, and the library's fallback counter must lie between the oracle's
// decided fallbacks and those plus its undecided pixels. The shares themselves are reported by
// lmm-stability (docs/bench/stability.md).
#include <gtest/gtest.h>

#include "stability_support.h"

namespace lmm::stability {
namespace {

constexpr double ambient = 0.05;

struct Sweep {
    float h, ki;
};

class FallbackSweep : public ::testing::TestWithParam<Sweep> {};

TEST_P(FallbackSweep, FallbackPointsAreExactlyRrta) {
    const Sweep sw = GetParam();
    Scene s = sphere_on_floor(64, 48, double(sw.h) * double(sw.ki));
    const SceneDesc sc = s.desc();
    size_t fallbacks_seen = 0;
    for (Path path : {Path::reference, Path::simd}) {
        const char* pn = path == Path::simd ? "simd" : "reference";
        Rendered r;
        ASSERT_TRUE(render_both(sc, path, sw.h, sw.ki, &r, ambient));
        const OracleCheck k = check_against_oracle(s, r, ambient, oracle_tol(r.lmm_prep.grid));
        EXPECT_EQ(k.lmm_off, 0u) << pn << ": " << k.first_lmm_off;
        EXPECT_EQ(k.fallback_not_rrta, 0u) << pn;
        const uint64_t fb = r.lmm.stats.lmm_fallbacks;
        EXPECT_GE(fb, k.fallbacks_decided) << pn;
        EXPECT_LE(fb, k.fallbacks_decided + k.hit_undecided) << pn;
        // Every fallback casts its shadow ray: LMM's shadow rays are exactly its fallbacks'
        // (one light, one ray per fallback point with n.l > 0).
        EXPECT_EQ(r.lmm.stats.shadow_rays, fb) << pn;
        fallbacks_seen += k.fallbacks_decided;
    }
    // With kI = 0.5 and h = 0.3 the first lattice plane above the floor lies at r exactly
    // and the floor's D(P) empties (to rounding): the sweep includes real fallbacks.
    if (sw.ki <= 1.0f) {
        EXPECT_GT(fallbacks_seen, 0u);
    }
}

INSTANTIATE_TEST_SUITE_P(Stability, FallbackSweep,
                         ::testing::Values(Sweep{0.15f, 0.5f}, Sweep{0.15f, 1.0f},
                                           Sweep{0.15f, 1.5f}, Sweep{0.15f, 3.0f},
                                           Sweep{0.3f, 0.5f}, Sweep{0.3f, 1.0f},
                                           Sweep{0.3f, 2.0f}, Sweep{0.05f, 1.0f}),
                         [](const ::testing::TestParamInfo<Sweep>& i) {
                             return "h" + std::to_string(int(i.param.h * 100 + 0.5f)) + "_ki" +
                                    std::to_string(int(i.param.ki * 10 + 0.5f));
                         });

}  // namespace
}  // namespace lmm::stability
