// SPD ray statistics (SPEC section 2): with the SPD testing rules (512 x 512, rays through the
// 513 x 513 pixel corners, depth 5, every ray of the rules traced), RRTA on the SIMD path
// reproduces Haines' published counts for three SPD scenes within 1 %.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>

#include "render_job.h"
#include "test_support.h"

namespace lmm {
namespace {

struct SpdCounts {
    const char* scene;
    // Haines' table, copied from /work/shared/scenes/README.md ("Published ray statistics for
    // these rules, from the SPD Readme"): eye hit rays, reflect rays, refract rays (+ TIR
    // events: the table counts a TIR event as a refract ray), shadow rays.
    double eye_hit, reflect, refract_plus_tir, shadow;
};

// gtest prints a failing parameter with this instead of its bytes.
void PrintTo(const SpdCounts& c, std::ostream* os) { *os << c.scene; }

const SpdCounts haines[] = {
    {"balls.nff", 263169, 175095, 0, 954368},
    {"tetra.nff", 49788, 0, 0, 46112},
    {"gears.nff", 245086, 304643, 207564, 2246955},
};

// Within 1 % of the published count; a published 0 must be measured 0.
void expect_within_1_percent(const char* scene, const char* what, uint64_t got, double want) {
    EXPECT_LE(std::fabs(double(got) - want), 0.01 * want)
        << scene << " " << what << ": measured " << got << ", Haines " << want << " ("
        << (want > 0 ? 100.0 * (double(got) - want) / want : 0.0) << " %)";
}

class SpdStats : public ::testing::TestWithParam<SpdCounts> {};

TEST_P(SpdStats, CountsMatchHainesTable) {
    const SpdCounts& want = GetParam();
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene(want.scene, &nff));
    nff.camera.width = 512;
    nff.camera.height = 512;
    host::JobOptions opt;
    opt.method = Method::rrta;
    opt.path = Path::simd;
    opt.spd = true;
    opt.threads = 2;
    host::Prepared prep;
    host::Frame frame;
    std::string err;
    ASSERT_TRUE(host::run(nff.desc(), opt, &prep, &frame, &err)) << err;
    const RayStats& s = frame.stats;
    std::printf("%s SPD: eye %llu, eye hit %llu, reflect %llu, refract %llu + TIR %llu, "
                "shadow %llu (%.0f ms)\n",
                want.scene, static_cast<unsigned long long>(s.eye_rays),
                static_cast<unsigned long long>(s.eye_hit_rays),
                static_cast<unsigned long long>(s.reflect_rays),
                static_cast<unsigned long long>(s.refract_rays),
                static_cast<unsigned long long>(s.tir_events),
                static_cast<unsigned long long>(s.shadow_rays), frame.render_ms);
    EXPECT_EQ(s.eye_rays, 513u * 513u);
    expect_within_1_percent(want.scene, "eye hit rays", s.eye_hit_rays, want.eye_hit);
    expect_within_1_percent(want.scene, "reflect rays", s.reflect_rays, want.reflect);
    expect_within_1_percent(want.scene, "refract rays + TIR", s.refract_rays + s.tir_events,
                            want.refract_plus_tir);
    expect_within_1_percent(want.scene, "shadow rays", s.shadow_rays, want.shadow);
    // RRTA forms no D(P).
    EXPECT_EQ(s.lmm_points, 0u);
}

INSTANTIATE_TEST_SUITE_P(Haines, SpdStats, ::testing::ValuesIn(haines), [](const auto& info) {
    const std::string s = info.param.scene;
    return s.substr(0, s.find('.'));
});

}  // namespace
}  // namespace lmm
