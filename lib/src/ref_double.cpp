// The reference path: the kernels instantiated on scalar double, the tests' ground truth.
#include "path_impl.h"

namespace lmm::detail {

void render_rows_reference(const SceneDesc& sc, const void* grid, const void* mesh,
                           const RenderParams& p, uint32_t y0, uint32_t y1, float* rgb,
                           float* scratch, RayStats& stats) {
    render_rows_path<double>(sc, grid, mesh, p, y0, y1, rgb, scratch, stats);
}

void light_mesh_compute_reference(const SceneDesc& sc, const void* grid, void* mesh,
                                  uint32_t b0, uint32_t b1) {
    light_mesh_compute_path<double>(sc, grid, mesh, b0, b1);
}

}  // namespace lmm::detail
