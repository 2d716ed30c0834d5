// Definitions behind path_entry.h for one number type; included once per path.
#pragma once
#include "kernels/render_impl.h"
#include "path_entry.h"

namespace lmm::detail {

template <class Real>
void render_rows_path(const SceneDesc& sc, const void* grid, const void* mesh,
                      const RenderParams& p, uint32_t y0, uint32_t y1, float* rgb,
                      float* scratch, RayStats& stats) {
    using S = num::Scalar<Real>;
    render_rows_impl<Real>(sc, grid_data<S>(grid),
                           mesh ? &light_mesh_data<S>(mesh) : nullptr, p, y0, y1, rgb, scratch,
                           stats);
}

template <class Real>
void light_mesh_compute_path(const SceneDesc& sc, const void* grid, void* mesh, uint32_t b0,
                             uint32_t b1) {
    using S = num::Scalar<Real>;
    light_mesh_compute_bricks<Real>(sc, grid_data<S>(grid),
                                    *static_cast<LightMeshData<S>*>(mesh), b0, b1);
}

}  // namespace lmm::detail
