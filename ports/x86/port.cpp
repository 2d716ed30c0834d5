// Instantiates the SIMD path for this port's architecture.
#include "port.h"
#include "path_impl.h"

namespace lmm::detail {

void render_rows_simd(const SceneDesc& sc, const void* grid, const void* mesh,
                      const RenderParams& p, uint32_t y0, uint32_t y1, float* rgb,
                      float* scratch, RayStats& stats) {
    render_rows_path<port::Real>(sc, grid, mesh, p, y0, y1, rgb, scratch, stats);
}

void light_mesh_compute_simd(const SceneDesc& sc, const void* grid, void* mesh, uint32_t b0,
                             uint32_t b1) {
    light_mesh_compute_path<port::Real>(sc, grid, mesh, b0, b1);
}

const char* simd_arch_name() { return port::arch_name; }
int simd_lanes() { return num::lanes<port::Real>; }

}  // namespace lmm::detail
