// Degenerate input beyond robustness_test.cpp and light_mesh_test.cpp (which cover NaN sphere
// centres, triangle and polygon vertices, negative radii, 2-vertex polygons, material indices,
// bad render parameters, h and kI NaN/Inf/0/negative and kI > 4, and a light mesh buffer one
// byte short): zero sizes, NaN and Inf in every other number of the scene, coordinates whose
// differences overflow float, a scene changed between grid build and render, h or kI at the
// ends of their range, coincident surfaces, and a light mesh far larger than the memory given.
// Every call returns its Status with a message naming the culprit, or renders a finite picture.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "stability_support.h"
#include "test_support.h"

namespace lmm::stability {
namespace {

const float nan = std::numeric_limits<float>::quiet_NaN();
const float inf = std::numeric_limits<float>::infinity();

test::SceneBuilder valid() {
    test::SceneBuilder sb;
    sb.material(0.8f);
    sb.material(0.5f, 0.2f, 0.5f, 1.5f);
    sb.sphere({0, 1, 0}, 1, 0);
    sb.triangle({2, 0, 0}, {3, 0, 0}, {2, 1, 0}, 0);
    sb.polygon({{-6, 0, -6}, {-6, 0, 6}, {6, 0, 6}, {6, 0, -6}}, 0);
    sb.box({-3, 0, -1}, {-2, 1, 0}, 1);
    sb.light({-4, 6, 2});
    sb.camera = Camera{{3, 4, 8}, {0, 0.5f, 0}, {0, 1, 0}, 45, 40, 30};
    return sb;
}

TEST(StabilityDegenerate, EveryNumberOfTheSceneIsChecked) {
    {
        Diagnostic d;
        ASSERT_EQ(scene_validate(valid().desc(), &d), Status::ok) << d.message;
    }
    struct Edit {
        const char* what;
        Status want;
        const char* names;
        void (*apply)(test::SceneBuilder&);
    };
    const Edit edits[] = {
        {"zero-radius sphere", Status::degenerate_scene, "sphere 0",
         [](test::SceneBuilder& s) { s.spheres[0].radius = 0; }},
        {"Inf sphere radius", Status::invalid_argument, "sphere 0",
         [](test::SceneBuilder& s) { s.spheres[0].radius = inf; }},
        {"NaN sphere radius", Status::invalid_argument, "sphere 0",
         [](test::SceneBuilder& s) { s.spheres[0].radius = nan; }},
        {"Inf sphere centre", Status::invalid_argument, "sphere 0",
         [](test::SceneBuilder& s) { s.spheres[0].centre.x = -inf; }},
        {"zero-area triangle (collinear)", Status::degenerate_scene, "triangle 0",
         [](test::SceneBuilder& s) { s.triangles[0].v[2] = {4, 0, 0}; }},
        {"zero-area triangle (two equal vertices)", Status::degenerate_scene, "triangle 0",
         [](test::SceneBuilder& s) { s.triangles[0].v[1] = s.triangles[0].v[0]; }},
        {"NaN vertex normal", Status::invalid_argument, "triangle 0",
         [](test::SceneBuilder& s) {
             s.triangles[0].has_normals = 1;
             s.triangles[0].normals[0] = {0, 0, 1}, s.triangles[0].normals[1] = {0, nan, 1};
             s.triangles[0].normals[2] = {0, 0, 1};
         }},
        {"zero-area polygon (collinear)", Status::degenerate_scene, "polygon 0",
         [](test::SceneBuilder& s) {
             for (int k = 0; k < 4; ++k) s.polygon_vertices[size_t(k)] = {float(k), 0, 0};
         }},
        {"polygon vertices past the array", Status::invalid_argument, "polygon 0",
         [](test::SceneBuilder& s) { s.polygons[0].first = 2; }},
        {"Inf polygon vertex", Status::invalid_argument, "polygon vertex 2",
         [](test::SceneBuilder& s) { s.polygon_vertices[2].y = inf; }},
        {"NaN box corner", Status::invalid_argument, "box 0",
         [](test::SceneBuilder& s) { s.boxes[0].max.z = nan; }},
        {"flat box", Status::degenerate_scene, "box 0",
         [](test::SceneBuilder& s) { s.boxes[0].max.y = s.boxes[0].min.y; }},
        {"inside-out box", Status::degenerate_scene, "box 0",
         [](test::SceneBuilder& s) { std::swap(s.boxes[0].min.x, s.boxes[0].max.x); }},
        {"NaN colour", Status::invalid_argument, "material 0",
         [](test::SceneBuilder& s) { s.materials[0].colour.y = nan; }},
        {"Inf kd", Status::invalid_argument, "material 0",
         [](test::SceneBuilder& s) { s.materials[0].kd = inf; }},
        {"NaN T", Status::invalid_argument, "material 1",
         [](test::SceneBuilder& s) { s.materials[1].t = nan; }},
        {"T > 1", Status::invalid_argument, "material 1",
         [](test::SceneBuilder& s) { s.materials[1].t = 1.5f; }},
        {"ior 0 with T > 0", Status::invalid_argument, "material 1",
         [](test::SceneBuilder& s) { s.materials[1].ior = 0; }},
        {"NaN shine", Status::invalid_argument, "material 1",
         [](test::SceneBuilder& s) { s.materials[1].shine = nan; }},
        {"Inf light position", Status::invalid_argument, "light 0",
         [](test::SceneBuilder& s) { s.lights[0].position.y = inf; }},
        {"NaN light intensity", Status::invalid_argument, "light 0",
         [](test::SceneBuilder& s) { s.lights[0].intensity.z = nan; }},
        {"NaN camera from", Status::invalid_argument, "camera",
         [](test::SceneBuilder& s) { s.camera.from.x = nan; }},
        {"Inf camera at", Status::invalid_argument, "camera",
         [](test::SceneBuilder& s) { s.camera.at.z = inf; }},
        {"NaN camera up", Status::invalid_argument, "camera",
         [](test::SceneBuilder& s) { s.camera.up.y = nan; }},
        {"NaN camera angle", Status::invalid_argument, "camera",
         [](test::SceneBuilder& s) { s.camera.angle_deg = nan; }},
        {"camera angle 0", Status::invalid_argument, "camera: angle",
         [](test::SceneBuilder& s) { s.camera.angle_deg = 0; }},
        {"camera angle 180", Status::invalid_argument, "camera: angle",
         [](test::SceneBuilder& s) { s.camera.angle_deg = 180; }},
        {"camera from = at", Status::invalid_argument, "camera",
         [](test::SceneBuilder& s) { s.camera.at = s.camera.from; }},
        {"camera up along the view", Status::invalid_argument, "camera",
         [](test::SceneBuilder& s) { s.camera.up = {-3, -3.5f, -8}; }},
        {"image width 0", Status::invalid_argument, "camera: resolution",
         [](test::SceneBuilder& s) { s.camera.width = 0; }},
        {"image height 1", Status::invalid_argument, "camera: resolution",
         [](test::SceneBuilder& s) { s.camera.height = 1; }},
        {"NaN background", Status::invalid_argument, "background",
         [](test::SceneBuilder& s) { s.background.x = nan; }},
    };
    for (const Edit& e : edits) {
        test::SceneBuilder sb = valid();
        e.apply(sb);
        test::expect_scene_refused(sb, e.want, e.names, e.what);
    }
}

/// Renders with both methods on both paths; true when every call succeeded and every pixel is
/// finite, else false with *why. `keep` receives the simd path's pictures.
bool renders_finite(const SceneDesc& sc, float h, float ki, std::string* why,
                    Rendered* keep = nullptr) {
    for (Path path : {Path::reference, Path::simd}) {
        Rendered r;
        const ::testing::AssertionResult ok = render_both(sc, path, h, ki, &r);
        if (!ok) {
            *why = ok.message();
            return false;
        }
        for (const auto* f : {&r.rrta, &r.lmm})
            for (float v : f->rgb)
                if (!std::isfinite(v)) {
                    *why = std::string("non-finite pixel on the ") +
                           (path == Path::simd ? "simd" : "reference") + " path";
                    return false;
                }
        if (keep && path == Path::simd) *keep = std::move(r);
    }
    return true;
}

// Finite numbers whose differences overflow float (a bounding box of 6e38) and lights
// out at 1e38: either a clear refusal naming the scene, or a finite picture. Never a crash.
TEST(StabilityDegenerate, HugeFiniteCoordinates) {
    struct Edit {
        const char* what;
        void (*apply)(test::SceneBuilder&);
    };
    const Edit edits[] = {
        {"spheres at +-3e38", [](test::SceneBuilder& s) {
             s.sphere({3e38f, 0, 0}, 1, 0), s.sphere({-3e38f, 0, 0}, 1, 0);
         }},
        {"sphere of radius 1e38", [](test::SceneBuilder& s) { s.sphere({0, -2e38f, 0}, 1e38f, 0); }},
        {"light at 1e38", [](test::SceneBuilder& s) { s.lights[0].position = {1e38f, 1e38f, 0}; }},
        {"light intensity 1e38", [](test::SceneBuilder& s) {
             s.lights[0].intensity = {1e38f, 1e38f, 1e38f};
         }},
        {"camera at 1e38", [](test::SceneBuilder& s) { s.camera.from = {1e38f, 1e38f, 1e38f}; }},
    };
    for (const Edit& e : edits) {
        test::SceneBuilder sb = valid();
        e.apply(sb);
        const SceneDesc sc = sb.desc();
        Diagnostic d;
        size_t n = 0;
        const Status st = grid_required_bytes(sc, GridParams{}, &n, &d);
        if (st != Status::ok) {
            EXPECT_STRNE(d.message, "") << e.what;
            continue;
        }
        // A refusal with a message is a clear answer; a picture must have no NaN, and no Inf
        // unless the light itself is 1e38 bright (then Inf radiance is the honest sum).
        const bool bright = std::string(e.what) == "light intensity 1e38";
        for (Path path : {Path::reference, Path::simd}) {
            Rendered r;
            const ::testing::AssertionResult ok = render_both(sc, path, 0.5f, 2.0f, &r);
            const char* pn = path == Path::simd ? "simd" : "reference";
            if (!ok) {
                EXPECT_NE(std::string(ok.message()).find("("), std::string::npos)
                    << e.what << " " << pn << ": " << ok.message();
                std::printf("  %s, %s: refused: %s\n", e.what, pn, ok.message());
                continue;
            }
            size_t nans = 0, infs = 0;
            for (const auto* f : {&r.rrta, &r.lmm})
                for (float v : f->rgb) nans += std::isnan(v), infs += std::isinf(v);
            EXPECT_EQ(nans, 0u) << e.what << " " << pn;
            if (!bright) {
                EXPECT_EQ(infs, 0u) << e.what << " " << pn;
            }
            std::printf("  %s, %s: rendered, %zu NaN, %zu Inf channels\n", e.what, pn, nans, infs);
        }
    }
}

// The grid and mesh belong to one scene; render_rows still gets the scene, which a caller may
// have changed since. A NaN camera or light must not turn into NaN pixels without a word.
TEST(StabilityDegenerate, RenderRowsRefusesAChangedInvalidScene) {
    test::SceneBuilder sb = valid();
    const SceneDesc good = sb.desc();
    test::BuiltGrid g;
    ASSERT_TRUE(test::build_grid(good, Precision::f32, &g));
    test::BuiltMesh m;
    ASSERT_TRUE(test::build_mesh(good, g.grid, 0.5f, 2.0f, Path::simd, &m));
    struct Edit {
        const char* what;
        const char* names;
        void (*apply)(SceneDesc&, test::SceneBuilder&);
    };
    const Edit edits[] = {
        {"NaN camera from", "camera", [](SceneDesc& s, test::SceneBuilder&) { s.camera.from.x = nan; }},
        {"NaN camera angle", "camera", [](SceneDesc& s, test::SceneBuilder&) { s.camera.angle_deg = nan; }},
        {"camera height 1", "camera", [](SceneDesc& s, test::SceneBuilder&) { s.camera.height = 1; }},
        {"NaN light position", "light 0", [](SceneDesc&, test::SceneBuilder& b) { b.lights[0].position.x = nan; }},
        {"Inf light intensity", "light 0", [](SceneDesc&, test::SceneBuilder& b) { b.lights[0].intensity.x = inf; }},
        {"NaN background", "background", [](SceneDesc& s, test::SceneBuilder&) { s.background.y = nan; }},
        {"NaN material colour", "material 0", [](SceneDesc&, test::SceneBuilder& b) { b.materials[0].colour.x = nan; }},
    };
    for (const Edit& e : edits) {
        test::SceneBuilder b = valid();
        SceneDesc sc = b.desc();
        e.apply(sc, b);
        for (Method method : {Method::rrta, Method::lmm}) {
            RenderParams p;
            p.method = method, p.path = Path::simd;
            std::vector<float> rgb(size_t(40) * 30 * 3, 7.0f);
            Diagnostic d;
            RayStats st;
            const Status s = render_rows(sc, g.grid, &m.mesh, p, 0, 1, rgb.data(), nullptr, 0, &st, &d);
            EXPECT_EQ(s, Status::invalid_argument) << e.what;
            EXPECT_NE(std::string(d.message).find(e.names), std::string::npos)
                << e.what << ": message \"" << d.message << "\"";
            EXPECT_EQ(st.eye_rays, 0u) << e.what;
        }
    }
}

// h and kI at the ends of their range: a denormal or tiny h is refused naming h (too many
// nodes); an h far above the scene size and a kI so small that r < eps are legal and give,
// respectively, a coarse mesh and no stored node at all, so that every point falls back to
// shadow rays and LMM is RRTA bit for bit.
TEST(StabilityDegenerate, HAndKiAtTheEndsOfTheirRange) {
    const test::SceneBuilder sb = valid();
    const SceneDesc sc = sb.desc();
    for (float h : {1e-45f, 1e-6f}) {
        host::JobOptions o;
        o.method = Method::lmm, o.h = h;
        host::Prepared p;
        std::string err;
        EXPECT_FALSE(host::prepare(sc, o, &p, &err)) << "h = " << h;
        EXPECT_NE(err.find("h = "), std::string::npos) << err;
        EXPECT_NE(err.find("out_of_range"), std::string::npos) << err;
    }
    std::string why;
    EXPECT_TRUE(renders_finite(sc, 1e30f, 4.0f, &why)) << "h = 1e30: " << why;
    Rendered r;
    EXPECT_TRUE(renders_finite(sc, 0.15f, 1e-30f, &why, &r)) << "kI = 1e-30: " << why;
    EXPECT_EQ(r.lmm_prep.mesh.stored_nodes, 0u);
    EXPECT_EQ(r.lmm.stats.lmm_fallbacks, r.lmm.stats.lmm_points);
    ASSERT_EQ(r.lmm.rgb.size(), r.rrta.rgb.size());
    EXPECT_EQ(std::memcmp(r.lmm.rgb.data(), r.rrta.rgb.data(), r.lmm.rgb.size() * sizeof(float)), 0);
}

// A light mesh far larger than the memory given: the size query says how much, init refuses
// with buffer_too_small, the bytes needed and a message naming the light mesh memory, and
// writes nothing past the buffer.
TEST(StabilityDegenerate, LightMeshLargerThanTheMemoryGiven) {
    const test::SceneBuilder sb = valid();
    const SceneDesc sc = sb.desc();
    test::BuiltGrid g;
    ASSERT_TRUE(test::build_grid(sc, Precision::f32, &g));
    LightMeshParams lp;
    lp.h = 0.02f, lp.ki = 2.0f;
    size_t need = 0;
    Diagnostic d;
    ASSERT_EQ(light_mesh_required_bytes(sc, g.grid, lp, &need, &d), Status::ok) << d.message;
    test::CanaryBuffer buf(1 << 20);
    EXPECT_GT(need, 2 * buf.size()) << "the case needs a mesh well above the memory given";
    LightMesh m;
    Diagnostic d2;
    EXPECT_EQ(light_mesh_init(sc, g.grid, lp, buf.data(), buf.size(), &m, &d2),
              Status::buffer_too_small);
    EXPECT_EQ(d2.bytes_needed, need);
    EXPECT_NE(std::string(d2.message).find("light mesh memory: " + std::to_string(need) +
                                           " bytes needed"),
              std::string::npos)
        << d2.message;
    EXPECT_TRUE(buf.tail_intact());
    // The grid likewise.
    size_t gneed = 0;
    ASSERT_EQ(grid_required_bytes(sc, GridParams{}, &gneed, nullptr), Status::ok);
    test::CanaryBuffer small(gneed / 2);
    Grid out;
    Diagnostic d3;
    EXPECT_EQ(grid_build(sc, GridParams{}, small.data(), small.size(), &out, &d3),
              Status::buffer_too_small);
    EXPECT_EQ(d3.bytes_needed, gneed);
    EXPECT_NE(std::string(d3.message).find("bytes needed"), std::string::npos) << d3.message;
    EXPECT_TRUE(small.tail_intact());
}

// Coincident surfaces: a floor given twice (same material) renders exactly as the single
// floor, up to float rounding (whichever copy a ray hits, the radiance is the same); with two
// colours, each pixel lies between the two single-floor pictures (it shows one of them).
TEST(StabilityDegenerate, CoincidentSurfaces) {
    Scene one = sphere_on_floor(48, 36);
    Scene same = one;
    same.block(one.blocks[0].lo, one.blocks[0].hi, one.blocks[0].mat);
    Scene other = one;
    const uint32_t green = other.mat(0.8, {0.2, 0.9, 0.3});
    Scene green_floor = one;
    green_floor.mats.push_back(other.mats.back());
    green_floor.blocks[0].mat = green;
    other.block(one.blocks[0].lo, one.blocks[0].hi, green);
    std::string why;
    Rendered r1, r2, r3, r4;
    for (Path path : {Path::reference, Path::simd}) {
        const char* pn = path == Path::simd ? "simd" : "reference";
        ASSERT_TRUE(render_both(one.desc(), path, default_h, default_ki, &r1));
        ASSERT_TRUE(render_both(same.desc(), path, default_h, default_ki, &r2));
        ASSERT_TRUE(render_both(other.desc(), path, default_h, default_ki, &r3));
        ASSERT_TRUE(render_both(green_floor.desc(), path, default_h, default_ki, &r4));
        size_t off_same = 0, off_between = 0;
        for (int m = 0; m < 2; ++m) {
            const auto& a = m ? r1.lmm.rgb : r1.rrta.rgb;
            const auto& b = m ? r2.lmm.rgb : r2.rrta.rgb;
            const auto& c = m ? r3.lmm.rgb : r3.rrta.rgb;
            const auto& g2 = m ? r4.lmm.rgb : r4.rrta.rgb;
            for (size_t i = 0; i < a.size(); ++i) {
                off_same += !(std::fabs(a[i] - b[i]) <= float(radiance_tol));
                const float lo = std::min(a[i], g2[i]), hi = std::max(a[i], g2[i]);
                off_between += !(c[i] >= lo - float(radiance_tol) && c[i] <= hi + float(radiance_tol));
            }
        }
        EXPECT_EQ(off_same, 0u) << pn;
        EXPECT_EQ(off_between, 0u) << pn;
    }
}

}  // namespace
}  // namespace lmm::stability
