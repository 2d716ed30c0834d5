// The accuracy contract, on the paper scenes at 160 x 120 (host::run, 2 threads), measured
// with the SPEC section 5 error measures (img::compare_images):
// - the SIMD path against the double reference: RRTA PSNR >= 80 dB and at most 0.01 % bad
//   pixels; LMM (h = 0.15, kI = 2) PSNR >= 60 dB and at most 0.1 % bad pixels;
// - the exact shortcuts of D(P) change no bit of the picture, in either path;
// - paper claim (c): the LMM image converges to RRTA as h shrinks (kI = 2): RMSE strictly
//   decreasing for h = 0.3, 0.15, 0.05 (at 320 x 240);
// - paper claim (a): away from light-visibility changes LMM and RRTA agree (<= 0.1 % bad
//   pixels); how those pixels are found is described at VisibilityMask below.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "geom/grid_data.h"
#include "image_metrics.h"
#include "kernels/grid_traverse.h"
#include "kernels/render_impl.h"
#include "kernels/whitted.h"
#include "render_job.h"
#include "test_support.h"

namespace lmm {
namespace {

using detail::Vec3;

constexpr uint32_t width = 160, height = 120;

struct Render {
    std::unique_ptr<host::Prepared> prep = std::make_unique<host::Prepared>();
    host::Frame frame;
};

// Renders are shared between all tests of this file (kept until the process exits): the key
// is (scene, method, path, h, shortcuts, width).
using Key = std::tuple<std::string, Method, Path, float, bool, uint32_t>;

class ImageCompare : public ::testing::Test {
protected:
    static std::map<std::string, std::unique_ptr<nff::NffScene>>& scenes() {
        static std::map<std::string, std::unique_ptr<nff::NffScene>> s;
        return s;
    }
    static std::map<Key, std::unique_ptr<Render>>& renders() {
        static std::map<Key, std::unique_ptr<Render>> r;
        return r;
    }
    // The scene with its camera set to w x (3 w / 4) pixels.
    static const nff::NffScene* scene(const std::string& name, uint32_t w = width) {
        auto& s = scenes()[name + "@" + std::to_string(w)];
        if (!s) {
            s = std::make_unique<nff::NffScene>();
            if (!test::load_scene(name, s.get())) return s.reset(), nullptr;
            s->camera.width = w;
            s->camera.height = w * 3 / 4;
        }
        return s.get();
    }

    static const Render* render(const std::string& name, Method method, Path path,
                                float h = 0.15f, bool shortcuts = true, uint32_t w = width) {
        const Key key{name, method, path, method == Method::lmm ? h : 0.0f, shortcuts, w};
        auto& r = renders()[key];
        if (r) return r.get();
        const nff::NffScene* sc = scene(name, w);
        if (!sc) return nullptr;
        host::JobOptions opt;
        opt.method = method;
        opt.path = path;
        opt.h = h;
        opt.ki = 2.0f;
        opt.lmm_shortcuts = shortcuts;
        opt.threads = 2;
        auto out = std::make_unique<Render>();
        std::string err;
        const bool ok = host::run(sc->desc(), opt, out->prep.get(), &out->frame, &err);
        EXPECT_TRUE(ok) << name << ": " << err;
        if (!ok) return nullptr;
        r = std::move(out);
        return r.get();
    }

    static img::ImageError compare(const Render& a, const Render& b,
                                   const uint8_t* mask = nullptr) {
        EXPECT_EQ(a.frame.rgb.size(), b.frame.rgb.size());
        return img::compare_images(a.frame.rgb.data(), b.frame.rgb.data(),
                                   a.frame.rgb.size() / 3, mask);
    }
};

class SimdVsReference : public ImageCompare, public ::testing::WithParamInterface<const char*> {};

TEST_P(SimdVsReference, Rrta) {
    const Render* s = render(GetParam(), Method::rrta, Path::simd);
    const Render* r = render(GetParam(), Method::rrta, Path::reference);
    ASSERT_TRUE(s && r);
    const img::ImageError e = compare(*s, *r);
    std::printf("%s RRTA simd vs reference: PSNR %.2f dB, bad %.5f %%, rmse %.3g, max %.3g\n",
                GetParam(), e.psnr_db, 100 * e.bad_pixel_share, e.rmse, e.max_abs);
    EXPECT_GE(e.psnr_db, 80.0);
    EXPECT_LE(e.bad_pixel_share, 0.0001);
}

TEST_P(SimdVsReference, Lmm) {
    const Render* s = render(GetParam(), Method::lmm, Path::simd);
    const Render* r = render(GetParam(), Method::lmm, Path::reference);
    ASSERT_TRUE(s && r);
    const img::ImageError e = compare(*s, *r);
    std::printf("%s LMM h=0.15 simd vs reference: PSNR %.2f dB, bad %.5f %%, rmse %.3g, max %.3g\n",
                GetParam(), e.psnr_db, 100 * e.bad_pixel_share, e.rmse, e.max_abs);
    EXPECT_GE(e.psnr_db, 60.0);
    EXPECT_LE(e.bad_pixel_share, 0.001);
}

// The shortcuts of D(P) are exact: the same floats, bit for bit, in both paths.
TEST_P(SimdVsReference, LmmShortcutsChangeNoBit) {
    for (Path path : {Path::simd, Path::reference}) {
        const Render* a = render(GetParam(), Method::lmm, path, 0.15f, true);
        const Render* b = render(GetParam(), Method::lmm, path, 0.15f, false);
        ASSERT_TRUE(a && b);
        ASSERT_EQ(a->frame.rgb.size(), b->frame.rgb.size());
        size_t differ = 0;
        for (size_t k = 0; k < a->frame.rgb.size(); ++k)
            differ += std::memcmp(&a->frame.rgb[k], &b->frame.rgb[k], sizeof(float)) != 0;
        EXPECT_EQ(differ, 0u) << (path == Path::simd ? "simd" : "reference") << ": " << differ
                              << " channels differ";
        // The literal way forms every D(P) in full; the shortcut way skips some.
        EXPECT_EQ(b->frame.stats.lmm_full_points + b->frame.stats.lmm_fallbacks,
                  b->frame.stats.lmm_points);
        EXPECT_EQ(a->frame.stats.lmm_points, b->frame.stats.lmm_points);
    }
}

// Claim (c): RMSE of LMM against RRTA (reference path, 320 x 240) strictly decreases with h.
TEST_P(SimdVsReference, LmmConvergesToRrtaAsHShrinks) {
    const Render* rrta = render(GetParam(), Method::rrta, Path::reference, 0, true, 320);
    ASSERT_TRUE(rrta);
    double last = HUGE_VAL;
    for (float h : {0.3f, 0.15f, 0.05f}) {
        const Render* lmm = render(GetParam(), Method::lmm, Path::reference, h, true, 320);
        ASSERT_TRUE(lmm);
        const img::ImageError e = compare(*lmm, *rrta);
        std::printf("%s LMM h=%.2f vs RRTA (reference, 320x240): rmse %.5f, PSNR %.2f dB, bad %.3f %%\n",
                    GetParam(), double(h), e.rmse, e.psnr_db, 100 * e.bad_pixel_share);
        EXPECT_LT(e.rmse, last) << "h = " << h;
        last = e.rmse;
    }
}

// Claim (a). A pixel is "away from light-visibility changes" when, at the primary hit point P
// of its eye ray (traced here with the double kernels, as the reference path does):
//   - the surface neither reflects nor transmits (Ks = 0 and T = 0), so the pixel shows the
//     direct light at P only and no shading from elsewhere;
//   - the visibility V(i, .) of every light (transmittance, SPEC formula (1)) is the same at
//     P + spawn offset * n (what RRTA's shadow ray sees) and at each of the 26 points
//     P + (r + h) u, u the normalised directions to the 26 neighbours of a cube, that lie in
//     front of the surface (u.n > 0). The nodes LMM averages lie within r of P and in front
//     of it; probing at r + h, one lattice step farther, covers the ball they come from with
//     margin, so a shadow border near P changes V at some probe.
// Background pixels are not counted (no visibility at all there).
class VisibilityMask : public ImageCompare, public ::testing::WithParamInterface<const char*> {
protected:
    static std::vector<uint8_t> mask(const SceneDesc& sc, const Grid& grid, double reach,
                                     size_t* counted) {
        const auto& g = detail::grid_data<double>(grid.data);
        const detail::CameraFrame<double> cam = detail::camera_frame<double>(sc.camera);
        std::vector<Vec3<double>> probes;
        for (int x = -1; x <= 1; ++x)
            for (int y = -1; y <= 1; ++y)
                for (int z = -1; z <= 1; ++z)
                    if (x || y || z)
                        probes.push_back(detail::normalize(Vec3<double>(x, y, z)));
        auto visibility = [&](const Vec3<double>& p, uint32_t li) {
            const Float3& lp = sc.lights[li].position;
            const Vec3<double> to = Vec3<double>(lp.x, lp.y, lp.z) - p;
            const double dist = detail::length(to);
            return detail::transmittance<double>(g, p, to * (1.0 / dist), dist, true);
        };
        std::vector<uint8_t> m(size_t(width) * height, 0);
        *counted = 0;
        for (uint32_t row = 0; row < height; ++row)
            for (uint32_t col = 0; col < width; ++col) {
                const double sx = (double(col) - cam.half_w) * cam.spacing;
                const double sy = (cam.half_h - double(row)) * cam.spacing;
                const Vec3<double> d =
                    detail::normalize(cam.fwd + cam.right * sx + cam.up * sy);
                const auto hit = detail::closest_hit<double>(g, cam.from, d, HUGE_VAL, true);
                if (hit.prim < 0) continue;
                const auto& prim = g.prims[uint32_t(hit.prim)];
                const Material& mat = sc.materials[prim.material];
                if (mat.ks != 0 || mat.t != 0) continue;
                const Vec3<double> P = cam.from + d * hit.t;
                Vec3<double> n = detail::surface_normals(g, prim, P).ng;
                if (detail::dot(n, d) > 0) n = -n;
                const Vec3<double> at = P + n * g.spawn_offset;
                bool same = true;
                for (uint32_t li = 0; li < sc.light_count && same; ++li) {
                    const double v0 = visibility(at, li);
                    for (const Vec3<double>& u : probes)
                        if (detail::dot(u, n) > 0 && visibility(P + u * reach, li) != v0) {
                            same = false;
                            break;
                        }
                }
                if (!same) continue;
                m[size_t(row) * width + col] = 1;
                ++*counted;
            }
        return m;
    }
};

TEST_P(VisibilityMask, LmmAgreesWithRrtaAwayFromVisibilityChanges) {
    const Render* rrta = render(GetParam(), Method::rrta, Path::reference);
    const Render* lmm = render(GetParam(), Method::lmm, Path::reference, 0.15f);
    ASSERT_TRUE(rrta && lmm);
    const nff::NffScene* sc = scene(GetParam());
    const double reach = double(lmm->prep->mesh.r) + double(lmm->prep->mesh.h);
    size_t counted = 0;
    const std::vector<uint8_t> m = mask(sc->desc(), rrta->prep->grid, reach, &counted);
    // The mask must leave most of the picture to compare (the floor and the opaque sphere).
    EXPECT_GT(counted, size_t(width) * height / 4);
    const img::ImageError e = compare(*lmm, *rrta, m.data());
    const img::ImageError all = compare(*lmm, *rrta);
    std::printf("%s LMM h=0.15 vs RRTA on %zu pixels away from visibility changes: bad %.4f %% "
                "(all pixels: %.4f %%), PSNR %.2f dB\n",
                GetParam(), counted, 100 * e.bad_pixel_share, 100 * all.bad_pixel_share,
                e.psnr_db);
    EXPECT_LE(e.bad_pixel_share, 0.001);
}

INSTANTIATE_TEST_SUITE_P(PaperScenes, SimdVsReference,
                         ::testing::Values("fig1.nff", "fig5.nff"),
                         [](const auto& info) {
                             return std::string(info.param).substr(0, 4);
                         });
INSTANTIATE_TEST_SUITE_P(PaperScenes, VisibilityMask, ::testing::Values("fig1.nff", "fig5.nff"),
                         [](const auto& info) {
                             return std::string(info.param).substr(0, 4);
                         });

}  // namespace
}  // namespace lmm
