// Robustness: no shadow acne (a lit plane is exactly the analytic radiance everywhere, in both
// methods and both paths), the LMM's m = 0 fallback gives exactly RRTA, and bad parameters or
// bad scenes are refused with the documented Status and a message naming the culprit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "geom/vec3.h"
#include "kernels/render_impl.h"
#include "render_job.h"
#include "test_support.h"

namespace lmm {
namespace {

using detail::Vec3;

constexpr uint32_t W = 160, H = 120;
const Float3 light_pos{2, 10, -1};
const Float3 colour{1.0f, 0.5f, 0.25f};
constexpr float kd = 0.8f, ambient = 0.05f;

// One big square polygon in the plane y = 0 (normal +y), a light above it, a camera looking
// down at 45 degrees; every pixel sees the plane.
test::SceneBuilder lit_plane() {
    test::SceneBuilder sb;
    sb.material(kd, 0, 0, 1, colour);
    sb.polygon({{-30, 0, -30}, {-30, 0, 30}, {30, 0, 30}, {30, 0, -30}}, 0);
    sb.light(light_pos);
    sb.camera = Camera{{0, 6, 6}, {0, 0, 0}, {0, 1, 0}, 40.0f, W, H};
    sb.background = {1, 0, 1};  // would show if a pixel missed the plane
    return sb;
}

// U = A Kd colour + I Kd colour (n.l) at the plane point seen through the pixel centre
// (SPEC section 2 with V = 1, Ks = 0, I = 1), computed in double from the SPEC camera.
std::vector<float> analytic_plane(const SceneDesc& sc) {
    const detail::CameraFrame<double> cam = detail::camera_frame<double>(sc.camera);
    std::vector<float> out(size_t(W) * H * 3);
    const Vec3<double> lp(light_pos.x, light_pos.y, light_pos.z);
    const double c[3] = {colour.x, colour.y, colour.z};
    for (uint32_t y = 0; y < H; ++y)
        for (uint32_t x = 0; x < W; ++x) {
            const double sx = (double(x) - cam.half_w) * cam.spacing;
            const double sy = (cam.half_h - double(y)) * cam.spacing;
            const Vec3<double> d = detail::normalize(cam.fwd + cam.right * sx + cam.up * sy);
            const Vec3<double> P = cam.from + d * (-cam.from.y / d.y);
            const double ndl = detail::normalize(lp - P).y;
            for (int k = 0; k < 3; ++k)
                out[(size_t(y) * W + x) * 3 + size_t(k)] =
                    float(double(ambient) * kd * c[k] + kd * c[k] * ndl);
        }
    return out;
}

struct Case {
    Method method;
    Path path;
    const char* name;
};
const Case all_cases[] = {{Method::rrta, Path::reference, "RRTA reference"},
                          {Method::rrta, Path::simd, "RRTA simd"},
                          {Method::lmm, Path::reference, "LMM reference"},
                          {Method::lmm, Path::simd, "LMM simd"}};

bool render(const SceneDesc& sc, Method m, Path p, float h, float ki, host::Frame* f) {
    host::JobOptions opt;
    opt.method = m, opt.path = p, opt.h = h, opt.ki = ki, opt.ambient = ambient;
    opt.threads = 2;
    host::Prepared prep;
    std::string err;
    const bool ok = host::run(sc, opt, &prep, f, &err);
    EXPECT_TRUE(ok) << err;
    return ok;
}

TEST(ShadowAcne, LitPlaneIsTheAnalyticRadianceEverywhere) {
    const test::SceneBuilder sb = lit_plane();
    const SceneDesc sc = sb.desc();
    const std::vector<float> want = analytic_plane(sc);
    for (const Case& c : all_cases) {
        host::Frame f;
        ASSERT_TRUE(render(sc, c.method, c.path, 0.5f, 2.0f, &f));
        size_t bad = 0;
        double worst = 0;
        for (size_t k = 0; k < want.size(); ++k) {
            const double e = std::fabs(double(f.rgb[k]) - double(want[k]));
            worst = std::fmax(worst, e);
            bad += !(e <= 1e-3);
        }
        EXPECT_EQ(bad, 0u) << c.name << ": " << bad << " channels off by more than 1e-3, worst "
                           << worst;
        EXPECT_EQ(f.stats.eye_hit_rays, uint64_t(W) * H) << c.name;
        if (c.method == Method::lmm) {
            EXPECT_EQ(f.stats.lmm_fallbacks, 0u) << c.name;
        }
    }
}

// With kI = 0.2 and h = 2 no stored node lies in front of the plane within r = 0.4 (the
// lattice planes nearest to y = 0 are at about -0.44 and +1.56), so every point has m = 0 and
// falls back to shadow rays: the picture must be RRTA's, bit for bit.
TEST(LmmFallback, NoNodeInFrontGivesExactlyRrta) {
    const test::SceneBuilder sb = lit_plane();
    const SceneDesc sc = sb.desc();
    for (Path p : {Path::reference, Path::simd}) {
        host::Frame rrta, lmm;
        ASSERT_TRUE(render(sc, Method::rrta, p, 2.0f, 0.2f, &rrta));
        ASSERT_TRUE(render(sc, Method::lmm, p, 2.0f, 0.2f, &lmm));
        EXPECT_GT(lmm.stats.lmm_fallbacks, 0u);
        EXPECT_EQ(lmm.stats.lmm_fallbacks, lmm.stats.lmm_points);
        EXPECT_EQ(lmm.stats.shadow_rays, rrta.stats.shadow_rays);
        ASSERT_EQ(lmm.rgb.size(), rrta.rgb.size());
        EXPECT_EQ(std::memcmp(lmm.rgb.data(), rrta.rgb.data(), lmm.rgb.size() * sizeof(float)), 0)
            << (p == Path::simd ? "simd" : "reference");
    }
}

// An opaque sheet lying in the plane of the scene's bounding-box top face, between the light
// and a floor: a shadow ray leaves the grid exactly where it crosses the sheet, and that
// crossing must still count (it once fell between the last cell's span and the grid's exit,
// 15 of 16 rays passed). Floor points well inside the shadow get the ambient term only, in
// every method and path (LMM: more than r inside, so every node of D(P) is shadowed too).
TEST(ShadowRays, SheetOnTheBoundingBoxFaceCastsItsShadow) {
    test::SceneBuilder sb;
    sb.material(kd, 0, 0, 1, colour);
    sb.polygon({{-4, 0, -4}, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4}}, 0);
    sb.polygon({{-1, 2, -1}, {-1, 2, 1}, {1, 2, 1}, {1, 2, -1}}, 0);  // y = 2 = bbox top
    sb.light({0, 10, 0});
    sb.camera = Camera{{0, 1.5f, 3}, {0, 0, 0}, {0, 1, 0}, 60.0f, W, H};
    const SceneDesc sc = sb.desc();
    const detail::CameraFrame<double> cam = detail::camera_frame<double>(sc.camera);
    const float h = 0.25f, ki = 2.0f;  // r = 0.5; the shadow's border is at |x|, |z| = 1.25
    for (const Case& c : all_cases) {
        host::Frame f;
        ASSERT_TRUE(render(sc, c.method, c.path, h, ki, &f));
        const double inside = c.method == Method::lmm ? 1.25 - 0.5 - 0.1 : 1.2;
        size_t checked = 0, lit = 0;
        for (uint32_t y = 0; y < H; ++y)
            for (uint32_t x = 0; x < W; ++x) {
                const double sx = (double(x) - cam.half_w) * cam.spacing;
                const double sy = (cam.half_h - double(y)) * cam.spacing;
                const Vec3<double> d = detail::normalize(cam.fwd + cam.right * sx + cam.up * sy);
                if (d.y >= 0) continue;
                const Vec3<double> P = cam.from + d * (-cam.from.y / d.y);
                if (std::fabs(P.x) >= inside || std::fabs(P.z) >= inside) continue;
                ++checked;
                for (int k = 0; k < 3; ++k) {
                    const double want = double(ambient) * kd * double((&colour.x)[k]);
                    lit += std::fabs(double(f.rgb[(size_t(y) * W + x) * 3 + size_t(k)]) - want) >
                           1e-6;
                }
            }
        EXPECT_GT(checked, 500u) << c.name;
        EXPECT_EQ(lit, 0u) << c.name << ": " << lit << " channels lit under the sheet";
    }
}

// render_rows refuses each bad parameter with its Status and a message, and writes nothing.
class RenderRowsArgs : public ::testing::Test {
protected:
    void SetUp() override {
        sb = lit_plane();
        sc = sb.desc();
        ASSERT_TRUE(test::build_grid(sc, Precision::f32, &g32));
        ASSERT_TRUE(test::build_grid(sc, Precision::f64, &g64));
        ASSERT_TRUE(test::build_mesh(sc, g32.grid, 0.5f, 2.0f, Path::simd, &mesh));
        rgb.assign(size_t(W) * H * 3, 7.0f);
    }
    void expect_refused(const Grid& g, const LightMesh* m, const RenderParams& p, uint32_t y0,
                        uint32_t y1, float* out, Status want, const char* what) {
        Diagnostic d;
        RayStats stats;
        alignas(64) static float scratch[2 * (W + 1) * 3];
        const Status st = render_rows(sc, g, m, p, y0, y1, out, scratch, sizeof scratch, &stats, &d);
        EXPECT_EQ(st, want) << what << ": " << status_name(st) << " " << d.message;
        EXPECT_EQ(d.status, want) << what;
        EXPECT_STRNE(d.message, "") << what;
        for (float v : rgb) ASSERT_EQ(v, 7.0f) << what << ": wrote into rgb";
        EXPECT_EQ(stats.eye_rays, 0u) << what;
    }
    test::SceneBuilder sb;
    SceneDesc sc;
    test::BuiltGrid g32, g64;
    test::BuiltMesh mesh;
    std::vector<float> rgb;
};

TEST_F(RenderRowsArgs, EachBadParameterHasItsStatus) {
    RenderParams p;
    p.method = Method::lmm, p.path = Path::simd;
    float* out = rgb.data();
    expect_refused(g32.grid, &mesh.mesh, p, 0, H + 1, out, Status::out_of_range, "rows past H");
    expect_refused(g32.grid, &mesh.mesh, p, 5, 4, out, Status::out_of_range, "row_begin > end");
    RenderParams q = p;
    q.max_depth = 0;
    expect_refused(g32.grid, &mesh.mesh, q, 0, 1, out, Status::invalid_argument, "max_depth 0");
    q.max_depth = 99;
    expect_refused(g32.grid, &mesh.mesh, q, 0, 1, out, Status::invalid_argument, "max_depth 99");
    expect_refused(g32.grid, &mesh.mesh, p, 0, 1, nullptr, Status::invalid_argument, "null rgb");
    q = p;
    q.ambient = -0.1f;
    expect_refused(g32.grid, &mesh.mesh, q, 0, 1, out, Status::invalid_argument, "ambient < 0");
    q.ambient = std::numeric_limits<float>::quiet_NaN();
    expect_refused(g32.grid, &mesh.mesh, q, 0, 1, out, Status::invalid_argument, "ambient NaN");
    q = p;
    q.path = Path::reference;  // needs an f64 grid
    expect_refused(g32.grid, &mesh.mesh, q, 0, 1, out, Status::invalid_argument,
                   "reference path on a float grid");
    q = p;
    q.method = Method::rrta;  // RRTA needs no mesh, but the simd path needs an f32 grid
    expect_refused(g64.grid, nullptr, q, 0, 1, out, Status::invalid_argument,
                   "simd path on a double grid");
    expect_refused(g32.grid, nullptr, p, 0, 1, out, Status::invalid_argument, "lmm, no mesh");
    q = p;
    q.path = Path::reference;
    expect_refused(g64.grid, &mesh.mesh, q, 0, 1, out, Status::invalid_argument,
                   "lmm with a mesh of the other precision");
    // SPD mode needs scratch memory.
    q = p;
    q.spd_corners = true;
    Diagnostic d;
    EXPECT_EQ(render_rows(sc, g32.grid, &mesh.mesh, q, 0, 1, out, nullptr, 0, nullptr, &d),
              Status::buffer_too_small);
    EXPECT_EQ(d.bytes_needed, render_scratch_bytes(sc, q));
    // And the good call works.
    RayStats stats;
    EXPECT_EQ(render_rows(sc, g32.grid, &mesh.mesh, p, 0, 1, out, nullptr, 0, &stats, &d),
              Status::ok)
        << d.message;
    EXPECT_EQ(stats.eye_rays, W);
}

// scene_validate: the right Status and a message naming the kind and index of the element.
test::SceneBuilder valid_scene() {
    test::SceneBuilder sb;
    sb.material(1.0f);
    for (int i = 0; i < 3; ++i) sb.sphere({float(i), 0, 0}, 0.5f, 0);
    sb.polygon({{0, -1, 0}, {1, -1, 0}, {1, -1, 1}}, 0);
    sb.polygon({{0, -2, 0}, {1, -2, 0}, {1, -2, 1}, {0, -2, 1}}, 0);
    sb.triangle({0, 3, 0}, {1, 3, 0}, {0, 3, 1}, 0);
    sb.triangle({0, 4, 0}, {1, 4, 0}, {0, 4, 1}, 0);
    sb.light({0, 10, 0});
    return sb;
}

TEST(SceneValidate, NamesTheOffendingElement) {
    {
        Diagnostic d;
        EXPECT_EQ(scene_validate(valid_scene().desc(), &d), Status::ok) << d.message;
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    test::SceneBuilder sb = valid_scene();
    sb.spheres[1].centre.y = nan;
    test::expect_scene_refused(sb, Status::invalid_argument, "sphere 1", "NaN sphere centre");
    sb = valid_scene();
    sb.triangles[1].v[2].x = nan;
    test::expect_scene_refused(sb, Status::invalid_argument, "triangle 1", "NaN triangle vertex");
    sb = valid_scene();
    sb.polygon_vertices[4].z = nan;
    test::expect_scene_refused(sb, Status::invalid_argument, "polygon vertex 4", "NaN polygon vertex");
    sb = valid_scene();
    sb.spheres[2].radius = -1;
    test::expect_scene_refused(sb, Status::degenerate_scene, "sphere 2", "negative radius");
    sb = valid_scene();
    sb.polygons[1].count = 2;
    test::expect_scene_refused(sb, Status::degenerate_scene, "polygon 1", "polygon with 2 vertices");
    sb = valid_scene();
    sb.spheres[2].material = 1;
    test::expect_scene_refused(sb, Status::invalid_argument, "sphere 2", "sphere material out of range");
    sb = valid_scene();
    sb.polygons[1].material = 9;
    test::expect_scene_refused(sb, Status::invalid_argument, "polygon 1", "polygon material out of range");
    sb = valid_scene();
    sb.triangles[1].material = 3;
    test::expect_scene_refused(sb, Status::invalid_argument, "triangle 1", "triangle material out of range");
}

// The host keeps its mesh block across builds (init tried on it first, grown on
// buffer_too_small): rebuilding into a block left by a coarser or a finer mesh gives the same
// mesh and the same picture as a fresh build, and a large enough block is not reallocated.
TEST(KeptBlocks, RebuildIntoAKeptBlockMatchesAFreshBuild) {
    nff::NffScene nffs;
    ASSERT_TRUE(test::load_scene("fig1.nff", &nffs));
    nffs.camera.width = W, nffs.camera.height = H;
    const SceneDesc sc = nffs.desc();
    host::Prepared kept;
    for (float h : {0.3f, 0.05f, 0.15f}) {
        host::JobOptions opt;
        opt.h = h, opt.threads = 2;
        const void* before = kept.mesh_mem.data();
        host::Frame fk, ff;
        host::Prepared fresh;
        std::string err;
        ASSERT_TRUE(host::run(sc, opt, &kept, &fk, &err)) << err;
        ASSERT_TRUE(host::run(sc, opt, &fresh, &ff, &err)) << err;
        EXPECT_EQ(kept.mesh.bytes, fresh.mesh.bytes) << "h = " << h;
        EXPECT_EQ(kept.mesh.stored_nodes, fresh.mesh.stored_nodes) << "h = " << h;
        EXPECT_EQ(kept.mesh.brick_count, fresh.mesh.brick_count) << "h = " << h;
        ASSERT_EQ(fk.rgb.size(), ff.rgb.size());
        EXPECT_EQ(std::memcmp(fk.rgb.data(), ff.rgb.data(), fk.rgb.size() * sizeof(float)), 0)
            << "h = " << h << ": the picture differs";
        // 0.15 needs less than the 0.05 block already held: no new allocation.
        if (h == 0.15f) {
            EXPECT_EQ(kept.mesh_mem.data(), before);
        }
    }
}

}  // namespace
}  // namespace lmm
