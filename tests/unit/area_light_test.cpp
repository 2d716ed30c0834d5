// Area-light sampling (RenderParams::light_radius / light_samples, kernels/area_light.h), the
// ground truth of soft shadows:
// - the kernel on its own, for a point P at the origin (normal +z) and a light sphere of
//   radius 2 centred 10 above it: V = 1 with nothing in the way, V = 0 in the umbra, V = T
//   behind a semitransparent sheet over the whole cone, and behind the straight edge of an
//   opaque half-plane the fraction of the cone that an independent quadrature finds, within
//   the sampling error; samples below the tangent plane count as blocked;
// - whole images: R -> 0 gives the RRTA picture, the SIMD path agrees with the reference,
//   the penumbra grows with R, the picture does not depend on how the rows are split over
//   calls, bad parameters are refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "geom/grid_data.h"
#include "image_metrics.h"
#include "kernels/area_light.h"
#include "port.h"
#include "render_job.h"
#include "test_support.h"

namespace lmm {
namespace {

using detail::Vec3;

constexpr double pi = 3.14159265358979323846;
constexpr float light_height = 10.0f, radius = 2.0f, sheet_z = 5.0f;

/// A 100 x 100 sheet at z = 5 covering x >= x0 (x0 <= -50: all of it), transmission t, and
/// two small spheres far below and above, off the cone, so that the bounding box has volume
/// and the sheet lies inside it (a polygon on the box's face can be missed by shadow rays:
/// crossings count in [t_enter, t_exit) of a cell, and the ray leaves the grid at its plane).
test::SceneBuilder sheet_scene(float x0, float t) {
    test::SceneBuilder b;
    const uint32_t m = b.material(0.8f, 0.0f, t, 1.0f);
    const float lo = x0 < -50 ? -50 : x0;
    b.polygon({{lo, -50, sheet_z}, {50, -50, sheet_z}, {50, 50, sheet_z}, {lo, 50, sheet_z}}, m);
    b.sphere({0, 0, -20}, 1, m);
    b.sphere({40, 40, 30}, 1, m);
    b.light({0, 0, light_height});
    return b;
}

/// V_R at P = origin for each lane of Real (lane k seeded with pixel `seed0 + k`), averaged
/// over the lanes; normal n.
template <class Real>
double visibility_at_origin(const SceneDesc& /*sc*/, const Grid& grid, uint32_t samples,
                            Vec3<float> n, uint32_t seed0, uint64_t* rays) {
    using S = detail::num::Scalar<Real>;
    constexpr int L = detail::num::lanes<Real>;
    const auto& g = detail::grid_data<S>(grid.data);
    RenderParams p;
    p.method = Method::rrta;
    p.light_radius = radius;
    p.light_samples = samples;
    alignas(64) S ids[L];
    for (int k = 0; k < L; ++k) ids[k] = S(seed0 + uint32_t(k));
    const Real zero(S(0));
    const Vec3<Real> P(zero, zero, zero);
    const Vec3<Real> nn(Vec3<S>(S(n.x), S(n.y), S(n.z)));
    const Real v = detail::area_light_visibility(
        g, p, Vec3<S>(S(0), S(0), S(light_height)), 0u, 1, P, nn, nn,
        detail::num::load<Real>(ids), Real(g.spawn_offset), detail::num::Mask<Real>(true), rays);
    alignas(64) S out[L];
    detail::num::store(v, out);
    double sum = 0;
    for (int k = 0; k < L; ++k) sum += double(out[k]);
    return sum / L;
}

/// Share of the cone (uniform in solid angle) that reaches past the sheet's edge x = x0 at
/// z = 5 to the sphere: direction (theta, phi) is blocked when 5 tan(theta) cos(phi) > x0.
/// Midpoint quadrature over cos(theta), the phi share in closed form.
double analytic_visible(double x0) {
    const double cos_max = std::sqrt(1.0 - double(radius * radius) /
                                               double(light_height * light_height));
    const double s = x0 / double(sheet_z);
    const int steps = 200000;
    double blocked = 0;
    for (int i = 0; i < steps; ++i) {
        const double c = cos_max + (1.0 - cos_max) * (i + 0.5) / steps;
        const double tan_t = std::sqrt(1.0 - c * c) / c;
        const double q = s / tan_t;
        blocked += q >= 1 ? 0.0 : q <= -1 ? 1.0 : std::acos(q) / pi;
    }
    return 1.0 - blocked / steps;
}

/// Three standard deviations of the mean of n independent 0/1 samples of mean v: a bound
/// that an even (stratified) set of directions meets with room to spare.
double sampling_bound(double v, double n) { return 3.0 * std::sqrt(v * (1 - v) / n) + 1e-6; }

template <class Real>
class AreaLightKernel : public ::testing::Test {};
using RealTypes = ::testing::Types<double, port::Real>;
TYPED_TEST_SUITE(AreaLightKernel, RealTypes);

template <class Real>
bool build_for(const test::SceneBuilder& b, test::BuiltGrid* g) {
    const bool is_double = std::is_same<detail::num::Scalar<Real>, double>::value;
    const auto r = test::build_grid(b.desc(), is_double ? Precision::f64 : Precision::f32, g);
    EXPECT_TRUE(r);
    return bool(r);
}

TYPED_TEST(AreaLightKernel, NothingInTheWaySeesTheWholeLight) {
    const test::SceneBuilder b = sheet_scene(40.0f, 0.0f);  // the sheet misses the cone
    test::BuiltGrid g;
    if (!build_for<TypeParam>(b, &g)) return;
    for (uint32_t n : {1u, 7u, 64u, 1024u}) {
        uint64_t rays = 0;
        EXPECT_EQ(visibility_at_origin<TypeParam>(b.desc(), g.grid, n, {0, 0, 1}, 0, &rays), 1.0)
            << n << " samples";
        EXPECT_EQ(rays, uint64_t(n) * detail::num::lanes<TypeParam>) << "one ray per sample";
    }
}

TYPED_TEST(AreaLightKernel, UmbraIsDark) {
    const test::SceneBuilder b = sheet_scene(-100.0f, 0.0f);  // the sheet covers the cone
    test::BuiltGrid g;
    if (!build_for<TypeParam>(b, &g)) return;
    for (uint32_t n : {1u, 16u, 256u}) {
        uint64_t rays = 0;
        EXPECT_EQ(visibility_at_origin<TypeParam>(b.desc(), g.grid, n, {0, 0, 1}, 3, &rays), 0.0)
            << n << " samples";
    }
}

TYPED_TEST(AreaLightKernel, SemitransparentSheetPassesItsTransmission) {
    const test::SceneBuilder b = sheet_scene(-100.0f, 0.5f);
    test::BuiltGrid g;
    if (!build_for<TypeParam>(b, &g)) return;
    uint64_t rays = 0;
    EXPECT_NEAR(visibility_at_origin<TypeParam>(b.desc(), g.grid, 64, {0, 0, 1}, 9, &rays), 0.5,
                1e-6);
}

TYPED_TEST(AreaLightKernel, HalfPlaneEdgeHidesTheAnalyticShare) {
    constexpr int L = detail::num::lanes<TypeParam>;
    for (float x0 : {0.0f, 0.3f, -0.6f}) {
        const test::SceneBuilder b = sheet_scene(x0, 0.0f);
        test::BuiltGrid g;
        if (!build_for<TypeParam>(b, &g)) return;
        const double want = analytic_visible(double(x0));
        for (uint32_t n : {16u, 64u, 1024u}) {
            // One point (pixel seed) at a time, then the mean over 64 seeds.
            double mean = 0;
            const int seeds = 64;
            for (int s = 0; s < seeds; s += L) {
                uint64_t rays = 0;
                const double v = visibility_at_origin<TypeParam>(b.desc(), g.grid, n, {0, 0, 1},
                                                                 uint32_t(s), &rays);
                if (L == 1) {
                    EXPECT_NEAR(v, want, sampling_bound(want, n))
                        << "x0 " << x0 << ", " << n << " samples, seed " << s;
                }
                mean += v * L;
            }
            mean /= seeds;
            std::printf("x0 %.1f, N %4u: mean V over %d seeds %.5f, analytic %.5f, bound %.5f\n",
                        double(x0), n, seeds, mean, want, sampling_bound(want, double(n) * seeds));
            EXPECT_NEAR(mean, want, sampling_bound(want, double(n) * seeds))
                << "x0 " << x0 << ", " << n << " samples, mean of " << seeds << " seeds";
        }
    }
    // The quadrature itself: the edge through the axis leaves exactly half.
    EXPECT_NEAR(analytic_visible(0.0), 0.5, 1e-9);
}

TYPED_TEST(AreaLightKernel, SamplesBelowTheTangentPlaneAreBlocked) {
    // Normal +x: the tangent plane x = 0 holds the cone's axis and cuts it in half.
    const test::SceneBuilder b = sheet_scene(40.0f, 0.0f);
    test::BuiltGrid g;
    if (!build_for<TypeParam>(b, &g)) return;
    uint64_t rays = 0;
    const double v =
        visibility_at_origin<TypeParam>(b.desc(), g.grid, 1024, {1, 0, 0}, 0, &rays);
    EXPECT_NEAR(v, 0.5, sampling_bound(0.5, 1024));
    EXPECT_LT(rays, uint64_t(1024) * detail::num::lanes<TypeParam>) << "hidden samples traced";
}

// --- Whole images ------------------------------------------------------------------------

constexpr uint32_t width = 160, height = 120;

host::Frame render_fig1(Method m, Path path, float r, uint32_t n, int threads = 2) {
    nff::NffScene s;
    host::Frame f;
    if (!test::load_scene("fig1.nff", &s)) return f;
    s.camera.width = width, s.camera.height = height;
    host::JobOptions o;
    o.method = m, o.path = path, o.threads = threads;
    o.light_radius = r, o.light_samples = n;
    host::Prepared prep;
    std::string err;
    EXPECT_TRUE(host::run(s.desc(), o, &prep, &f, &err)) << err;
    return f;
}

img::ImageError compare(const host::Frame& a, const host::Frame& b) {
    EXPECT_EQ(a.rgb.size(), b.rgb.size());
    if (a.rgb.size() != b.rgb.size() || a.rgb.empty()) return {1e9, 1e9, 0, 1};
    return img::compare_images(a.rgb.data(), b.rgb.data(), a.rgb.size() / 3);
}

TEST(AreaLightImage, VanishingRadiusGivesTheRrtaPicture) {
    // R = 1e-6 of a scene about 10 units across: the samples' directions differ from the
    // centre direction by about a float rounding of it, so no shadow boundary moves.
    for (Path path : {Path::reference, Path::simd}) {
        const host::Frame rrta = render_fig1(Method::rrta, path, 0, 0);
        const host::Frame area = render_fig1(Method::rrta, path, 1e-6f, 4);
        const img::ImageError e = compare(area, rrta);
        std::printf("%s: area light R=1e-6 N=4 vs RRTA: rmse %.3g, max %.3g, bad %.4f %%\n",
                    path == Path::simd ? "simd" : "reference", e.rmse, e.max_abs,
                    100 * e.bad_pixel_share);
        EXPECT_EQ(e.bad_pixel_share, 0.0);
        EXPECT_LT(e.max_abs, 1e-5);
        EXPECT_GT(area.stats.shadow_rays, 3 * rrta.stats.shadow_rays) << "4 rays per point";
    }
}

TEST(AreaLightImage, SimdAgreesWithTheReference) {
    const host::Frame ref = render_fig1(Method::rrta, Path::reference, 0.5f, 16);
    const host::Frame simd = render_fig1(Method::rrta, Path::simd, 0.5f, 16);
    const img::ImageError e = compare(simd, ref);
    std::printf("area light R=0.5 N=16, simd vs reference: PSNR %.2f dB, bad %.4f %%, rmse %.3g\n",
                e.psnr_db, 100 * e.bad_pixel_share, e.rmse);
    // Both paths take the same directions; a sample flips only where float and double
    // disagree about a ray grazing a silhouette (a step of 1/16 in V at that pixel).
    EXPECT_GE(e.psnr_db, 60.0);
    EXPECT_LE(e.bad_pixel_share, 0.001);
}

TEST(AreaLightImage, PenumbraGrowsWithTheRadius) {
    // The area-light picture departs from RRTA's hard shadows in the penumbra, which widens
    // with R: the RMSE against RRTA grows with R and stays a small share of the picture.
    const host::Frame rrta = render_fig1(Method::rrta, Path::simd, 0, 0);
    double last = 0;
    for (float r : {0.25f, 0.5f, 1.0f}) {
        const img::ImageError e = compare(render_fig1(Method::rrta, Path::simd, r, 64), rrta);
        std::printf("area light R=%.2f N=64 vs RRTA: rmse %.4g, bad %.3f %%\n", double(r), e.rmse,
                    100 * e.bad_pixel_share);
        EXPECT_GT(e.rmse, last) << "R " << r;
        EXPECT_LT(e.bad_pixel_share, 0.25) << "R " << r;
        last = e.rmse;
    }
}

TEST(AreaLightImage, SameImageWhateverTheRowSplit) {
    nff::NffScene s;
    ASSERT_TRUE(test::load_scene("fig1.nff", &s));
    s.camera.width = 64, s.camera.height = 48;
    const SceneDesc sc = s.desc();
    test::BuiltGrid g;
    ASSERT_TRUE(test::build_grid(sc, Precision::f32, &g));
    RenderParams p;
    p.method = Method::rrta;
    p.light_radius = 0.5f;
    p.light_samples = 8;
    std::vector<float> whole(64 * 48 * 3), pieces(64 * 48 * 3), again(64 * 48 * 3);
    Diagnostic d;
    ASSERT_EQ(render_rows(sc, g.grid, nullptr, p, 0, 48, whole.data(), nullptr, 0, nullptr, &d),
              Status::ok)
        << d.message;
    for (uint32_t y = 0; y < 48; y += 7) {
        const uint32_t y1 = y + 7 < 48 ? y + 7 : 48;
        ASSERT_EQ(render_rows(sc, g.grid, nullptr, p, y, y1, pieces.data() + y * 64 * 3, nullptr,
                              0, nullptr, &d),
                  Status::ok);
    }
    ASSERT_EQ(render_rows(sc, g.grid, nullptr, p, 0, 48, again.data(), nullptr, 0, nullptr, &d),
              Status::ok);
    EXPECT_EQ(std::memcmp(whole.data(), pieces.data(), whole.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(whole.data(), again.data(), whole.size() * sizeof(float)), 0);
}

TEST(AreaLightApi, BadParametersAreRefusedByName) {
    nff::NffScene s;
    ASSERT_TRUE(test::load_scene("fig1.nff", &s));
    s.camera.width = 8, s.camera.height = 6;
    const SceneDesc sc = s.desc();
    test::BuiltGrid g;
    ASSERT_TRUE(test::build_grid(sc, Precision::f32, &g));
    std::vector<float> rgb(8 * 6 * 3);
    struct Bad {
        float r;
        uint32_t n;
        Method m;
        Status want;
        const char* word;
    };
    const Bad cases[] = {
        {-1.0f, 4, Method::rrta, Status::invalid_argument, "light_radius"},
        {std::nanf(""), 4, Method::rrta, Status::invalid_argument, "light_radius"},
        {INFINITY, 4, Method::rrta, Status::invalid_argument, "light_radius"},
        {0.5f, 0, Method::rrta, Status::invalid_argument, "light_samples"},
        {0.0f, 4, Method::rrta, Status::invalid_argument, "light_radius"},
        {0.5f, max_light_samples + 1, Method::rrta, Status::out_of_range, "light_samples"},
        {0.5f, 4, Method::lmm, Status::invalid_argument, "method rrta"},
    };
    test::BuiltMesh mesh;
    ASSERT_TRUE(test::build_mesh(sc, g.grid, 0.3f, 2.0f, Path::simd, &mesh));
    for (const Bad& c : cases) {
        RenderParams p;
        p.method = c.m;
        p.light_radius = c.r;
        p.light_samples = c.n;
        Diagnostic d;
        EXPECT_EQ(render_rows(sc, g.grid, &mesh.mesh, p, 0, 6, rgb.data(), nullptr, 0, nullptr,
                              &d),
                  c.want)
            << c.r << " " << c.n;
        EXPECT_NE(std::strstr(d.message, c.word), nullptr) << d.message;
    }
}

}  // namespace
}  // namespace lmm
