// Rendering: Whitted ray tracing (RRTA, SPEC section 2) with hard shadows from shadow rays, or
// the light meshes method (LMM, SPEC section 3), whose visibility comes from the light mesh.
// The caller owns every buffer and splits the image into row ranges for its threads; the
// library spawns no threads and never allocates.
#pragma once
#include <cstddef>
#include <cstdint>

#include "lmm/config.h"
#include "lmm/light_mesh.h"

namespace lmm {

enum class Method : uint32_t { rrta = 0, lmm = 1 };

struct RenderParams {
    Method method = Method::lmm;
    Path path = Path::simd;
    float ambient = 0.05f;       // A of SPEC section 2
    uint32_t max_depth = 5;      // ray tree depth, eye ray = 1; at most LMM_MAX_DEPTH
    bool spd_corners = false;    // SPD mode: rays through the (W+1) x (H+1) pixel corners,
                                 // pixel = mean of its 4 corners; every ray is traced
    bool lmm_shortcuts = true;   // exact shortcuts of D(P) (same picture as the literal way)
    // Area lights, the ground truth of soft shadows (Method::rrta only; both 0 = point lights,
    // the default). Each point light becomes a sphere of radius light_radius (scene units)
    // around its position, and V(i,P) of SPEC section 2 becomes
    //   V_R(i,P) = (1/N) sum_k V_k,  N = light_samples,
    // where V_k is the product of T over the crossings of the segment from P to the nearer
    // point of the sphere along sample direction k (0 behind an opaque surface, 0 when the
    // direction lies below P's tangent plane), and the N directions cover the cone the sphere
    // subtends from P evenly in solid angle: a golden-ratio lattice shifted per point by a
    // fixed hash of (pixel, light, ray depth), so every run gives the same image. Omega(i,P)
    // stays the point light's (centre direction), so V_R compares directly with LMM's vbar.
    // A point inside the sphere sees the light as a point. N shadow rays per light per point.
    float light_radius = 0.0f;   // R >= 0, > 0 exactly when light_samples > 0
    uint32_t light_samples = 0;  // N, at most max_light_samples
};

/// Largest RenderParams::light_samples.
constexpr uint32_t max_light_samples = 65536;

/// Ray statistics of SPEC section 2, plus the light mesh's interpolation counters.
struct RayStats {
    uint64_t eye_rays = 0, eye_hit_rays = 0, reflect_rays = 0, refract_rays = 0,
             tir_events = 0, shadow_rays = 0;
    uint64_t lmm_points = 0;      // points where D(P) was formed (some light with n.l > 0)
    uint64_t lmm_fallbacks = 0;   // of those, m = 0: shadow rays instead
    uint64_t lmm_full_points = 0; // points whose D(P) was formed in full (not by a shortcut)
    uint64_t lmm_certified_points = 0;  // points settled by a certified node (a shortcut)
    uint64_t lmm_nodes = 0;       // sum of m over the full points
    uint64_t node_tests = 0;      // segment tests P -> node
    void add(const RayStats& o);
};

/// Bytes of scratch memory render_rows needs for this image width and mode.
size_t render_scratch_bytes(const SceneDesc& scene, const RenderParams& params);

/// Renders rows [row_begin, row_end) of the camera's image into `rgb` (linear RGB floats,
/// (row_end - row_begin) * width * 3, row row_begin first). `mesh` is needed for Method::lmm
/// and must be computed with the same grid, every brick of it; with the shortcuts on, LMM
/// fills the mesh's certificate cache (lmm/light_mesh.h), so renders from several threads
/// share the mesh but must not overlap light_mesh_compute. Statistics are added to *stats
/// when not null.
/// In SPD mode, ray counts of corner row y are credited to the range holding row y (the last
/// range also gets corner row H), so ranges that tile the image count every ray once.
[[nodiscard]] Status render_rows(const SceneDesc& scene, const Grid& grid, const LightMesh* mesh,
                                 const RenderParams& params, uint32_t row_begin,
                                 uint32_t row_end, float* rgb, void* scratch,
                                 size_t scratch_bytes, RayStats* stats,
                                 Diagnostic* diag = nullptr);

}  // namespace lmm
