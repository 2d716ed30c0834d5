// Temporal stability: the camera orbits (0.25 degrees a step) and, separately, the light moves
// (0.02 units a step) in 60 steps over the sphere-on-floor scene; flicker = mean absolute
// change of the shadow factor per frame pair over the shadow and penumbra pixels
// (stability_temporal.h). Bound: a moving shadow border changes the shadow factor, summed over
// the pixels, by contrast x displacement x border length whatever the border's profile, as
// long as the profile is monotone; the soft LMM border and the hard RRTA border therefore have
// the same mean flicker over one mask in the continuum limit. The LMM profile is a staircase
// of node flips and RRTA flips whole pixels; the test allows 25 % for that: LMM's mean flicker
// at most 1.25 x RRTA's, on both paths. The worst single frame pair is reported, not asserted
// (docs/bench/stability.md: under light motion LMM pops).
#include <gtest/gtest.h>

#include <numeric>

#include "stability_temporal.h"

namespace lmm::stability {
namespace {

double mean(const std::vector<double>& v) {
    return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}

void expect_bounded(bool camera, double step) {
    const Scene s = sphere_on_floor(80, 60);
    for (Path path : {Path::reference, Path::simd}) {
        const char* what = camera ? "camera" : "light";
        const FlickerSeries f = flicker(s, camera, 61, step, path);
        ASSERT_TRUE(f.error.empty()) << f.error;
        ASSERT_EQ(f.rrta.size(), 60u);
        for (size_t m : f.mask) ASSERT_GT(m, 100u) << what << ": too few shadow pixels to measure";
        const double r = mean(f.rrta), l = mean(f.lmm);
        EXPECT_GT(r, 0.0) << what;  // the shadows do move
        EXPECT_LE(l, 1.25 * r) << what << (path == Path::simd ? " simd" : " reference")
                               << ": LMM mean flicker " << l << ", RRTA " << r;
        std::printf("  %s moves, %s: mean flicker RRTA %.5f LMM %.5f (LMM / RRTA %.3f)\n", what,
                    path == Path::simd ? "simd" : "reference", r, l, l / r);
    }
}

TEST(StabilityTemporal, CameraOrbitFlickerOfLmmIsNoWorseThanRrta) { expect_bounded(true, 0.25); }

TEST(StabilityTemporal, MovingLightFlickerOfLmmIsNoWorseThanRrta) { expect_bounded(false, 0.02); }

}  // namespace
}  // namespace lmm::stability
