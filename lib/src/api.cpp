// Public render and light-mesh entry points: validate, then dispatch to the path.
#include "diag.h"
#include "geom/sealed_solids.h"
#include "lmm/render.h"
#include "path_entry.h"
#include "scene_check.h"

namespace lmm {
using detail::fail;

void RayStats::add(const RayStats& o) {
    eye_rays += o.eye_rays, eye_hit_rays += o.eye_hit_rays, reflect_rays += o.reflect_rays;
    refract_rays += o.refract_rays, tir_events += o.tir_events, shadow_rays += o.shadow_rays;
    lmm_points += o.lmm_points, lmm_fallbacks += o.lmm_fallbacks;
    lmm_full_points += o.lmm_full_points, lmm_certified_points += o.lmm_certified_points;
    lmm_nodes += o.lmm_nodes, node_tests += o.node_tests;
}

namespace {

Status check_path(const Grid& grid, Path path, Diagnostic* diag) {
    if (!grid.data) return fail(diag, Status::invalid_argument, "grid is not built");
    if (path == Path::reference && grid.precision != Precision::f64)
        return fail(diag, Status::invalid_argument,
                    "path reference needs a grid built with Precision::f64");
    if (path == Path::simd && grid.precision != Precision::f32)
        return fail(diag, Status::invalid_argument,
                    "path simd needs a grid built with Precision::f32");
    if (path != Path::reference && path != Path::simd)
        return fail(diag, Status::invalid_argument, "unknown path");
    return Status::ok;
}

}  // namespace

Status light_mesh_compute(const SceneDesc& scene, const Grid& grid, const LightMesh& mesh,
                          Path path, uint32_t b0, uint32_t b1, Diagnostic* diag) {
    if (Status st = check_path(grid, path, diag); st != Status::ok) return st;
    if (!mesh.data || mesh.precision != grid.precision)
        return fail(diag, Status::invalid_argument, "light mesh: not built for this grid");
    if (b0 > b1 || b1 > mesh.brick_count)
        return fail(diag, Status::out_of_range, "light mesh: bricks [%u, %u) not in [0, %u)",
                    b0, b1, mesh.brick_count);
    if (mesh.light_count != scene.light_count)
        return fail(diag, Status::invalid_argument, "light mesh: built for %u lights, scene has %u",
                    mesh.light_count, scene.light_count);
    if (Status st = detail::validate_lights(scene, diag); st != Status::ok) return st;
    // The node payload is the only part light_mesh_compute writes; it lives in caller memory.
    void* data = const_cast<void*>(mesh.data);
    if (path == Path::reference) detail::light_mesh_compute_reference(scene, grid.data, data, b0, b1);
    else detail::light_mesh_compute_simd(scene, grid.data, data, b0, b1);
    return Status::ok;
}

size_t render_scratch_bytes(const SceneDesc& scene, const RenderParams& params) {
    return params.spd_corners ? 2 * (size_t(scene.camera.width) + 1) * 3 * sizeof(float) : 0;
}

Status render_rows(const SceneDesc& scene, const Grid& grid, const LightMesh* mesh,
                   const RenderParams& p, uint32_t y0, uint32_t y1, float* rgb, void* scratch,
                   size_t scratch_bytes, RayStats* stats, Diagnostic* diag) {
    if (Status st = check_path(grid, p.path, diag); st != Status::ok) return st;
    if (p.method != Method::rrta && p.method != Method::lmm)
        return fail(diag, Status::invalid_argument, "unknown method");
    if (p.method == Method::lmm && (!mesh || !mesh->data || mesh->precision != grid.precision))
        return fail(diag, Status::invalid_argument,
                    "method lmm needs a light mesh built with this grid's precision");
    if (p.method == Method::lmm)
        if (Status st = detail::check_sealed_camera(scene, grid, *mesh, diag); st != Status::ok)
            return st;
    if (!(p.ambient >= 0) || !detail::finite(p.ambient))
        return fail(diag, Status::invalid_argument, "ambient %g must be >= 0", double(p.ambient));
    if (p.max_depth < 1 || p.max_depth > uint32_t(max_depth))
        return fail(diag, Status::invalid_argument, "max_depth %u not in 1..%d", p.max_depth,
                    max_depth);
    if (!(p.light_radius >= 0) || !detail::finite(p.light_radius))
        return fail(diag, Status::invalid_argument, "light_radius %g must be finite and >= 0",
                    double(p.light_radius));
    if (p.light_samples > max_light_samples)
        return fail(diag, Status::out_of_range, "light_samples %u exceeds %u", p.light_samples,
                    max_light_samples);
    if ((p.light_radius > 0) != (p.light_samples > 0))
        return fail(diag, Status::invalid_argument,
                    "light_radius %g and light_samples %u: both 0 (point lights) or both > 0 "
                    "(area lights)", double(p.light_radius), p.light_samples);
    if (p.light_samples > 0 && p.method != Method::rrta)
        return fail(diag, Status::invalid_argument,
                    "area lights (light_samples %u) need method rrta: LMM takes its visibility "
                    "from the light mesh", p.light_samples);
    if (scene.light_count > uint32_t(max_lights))
        return fail(diag, Status::out_of_range, "%u lights, this build shades at most %d",
                    scene.light_count, max_lights);
    // The scene's shading numbers are read afresh from `scene`, which may have changed since
    // the grid was built (O(materials + lights), cheap beside any row).
    if (Status st = detail::validate_shading(scene, diag); st != Status::ok) return st;
    if (y0 > y1 || y1 > scene.camera.height)
        return fail(diag, Status::out_of_range, "rows [%u, %u) not in [0, %u)", y0, y1,
                    scene.camera.height);
    if (!rgb && y1 > y0) return fail(diag, Status::invalid_argument, "rgb is null");
    const size_t need = render_scratch_bytes(scene, p);
    if (need && (!scratch || scratch_bytes < need))
        return detail::too_small(diag, "render scratch", need, scratch_bytes);
    if (need && reinterpret_cast<uintptr_t>(scratch) % alignof(float))
        return fail(diag, Status::misaligned, "render scratch: not aligned for float");
    RayStats local;
    float* sf = static_cast<float*>(scratch);
    const void* md = p.method == Method::lmm ? mesh->data : nullptr;
    if (p.path == Path::reference)
        detail::render_rows_reference(scene, grid.data, md, p, y0, y1, rgb, sf, local);
    else
        detail::render_rows_simd(scene, grid.data, md, p, y0, y1, rgb, sf, local);
    if (stats) stats->add(local);
    return Status::ok;
}

}  // namespace lmm
