// The acceleration structure: a uniform grid over the scene's bounding box. Each cell lists the
// primitives that touch it; all lists live in one flat index array (cell c owns
// items[start[c] .. start[c+1])), so the grid is three arrays and a header in caller memory.
//
// Resolution: cells shaped like the bounding box, about k cells per primitive (cell edge =
// cbrt(volume / (k N))), each axis clamped to [1, max_resolution]. GridParams::
// cells_per_primitive > 0 fixes k. With 0 (the default) k is chosen among 1/8, 1/4, ..., 64
// (at most 2^22 cells) by a cost model per ray: cell steps and primitive tests of random lines
// through the box (Cauchy-Crofton: a line meets a cell with probability area(cell) /
// area(box)) plus the list length of the cells rays start and end in (estimated from a fixed
// hash sample of cell entries), with constants per precision measured on the demo scenes
// (lib/src/build/grid_build.cpp documents them). The choice needs no memory, so the size query
// and the build make the same one.
// Primitives are entered into the cells their bounding box overlaps, and planar primitives
// only into cells their plane crosses.
#pragma once
#include <cstddef>
#include <cstdint>

#include "lmm/scene.h"

namespace lmm {

/// Number type of a path: the grid stores primitives in it.
enum class Precision : uint32_t { f64 = 0, f32 = 1 };

struct GridParams {
    Precision precision = Precision::f32;
    float cells_per_primitive = 0.0f;  // 0 = automatic (cost model), else fixed in (0, 1024]
    uint32_t max_resolution = 256;
};

/// A built grid; points into the caller's memory and needs no destroy call.
struct Grid {
    const void* data = nullptr;
    Precision precision = Precision::f32;
    uint32_t resolution[3] = {0, 0, 0};
    uint32_t primitive_count = 0;
    uint32_t item_count = 0;  // sum of the cell list lengths
    size_t bytes = 0;         // memory in use
    Float3 bounds_min = {0, 0, 0}, bounds_max = {0, 0, 0};
};

/// Bytes grid_build needs for this scene (memory aligned to memory_alignment).
[[nodiscard]] Status grid_required_bytes(const SceneDesc& scene, const GridParams& params,
                                         size_t* bytes, Diagnostic* diag = nullptr);

/// Builds the grid into `mem`. Validates the scene first (scene_validate).
[[nodiscard]] Status grid_build(const SceneDesc& scene, const GridParams& params, void* mem,
                                size_t bytes, Grid* out, Diagnostic* diag = nullptr);

}  // namespace lmm
