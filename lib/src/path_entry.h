// The entry points each path instantiates: the reference path in ref_double.cpp, the SIMD path
// in the port's port.cpp (built with the port's flags). api.cpp validates and dispatches.
#pragma once
#include "lmm/render.h"

namespace lmm::detail {

void render_rows_reference(const SceneDesc&, const void* grid, const void* mesh,
                           const RenderParams&, uint32_t row_begin, uint32_t row_end, float* rgb,
                           float* scratch, RayStats& stats);
void render_rows_simd(const SceneDesc&, const void* grid, const void* mesh, const RenderParams&,
                      uint32_t row_begin, uint32_t row_end, float* rgb, float* scratch,
                      RayStats& stats);
void light_mesh_compute_reference(const SceneDesc&, const void* grid, void* mesh, uint32_t b0,
                                  uint32_t b1);
void light_mesh_compute_simd(const SceneDesc&, const void* grid, void* mesh, uint32_t b0,
                             uint32_t b1);

/// What the port compiled: xsimd architecture name ("scalar" without one) and float lanes.
const char* simd_arch_name();
int simd_lanes();

}  // namespace lmm::detail
