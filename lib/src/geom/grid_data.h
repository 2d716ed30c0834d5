// The grid's layout in memory, as the kernels read it: a header followed by its arrays.
#pragma once
#include <algorithm>
#include "geom/prim.h"

namespace lmm::detail {

template <class S>
struct GridData {
    Vec3<S> bmin, bmax;      // bounding box of every primitive
    Vec3<S> cell, inv_cell;  // cell edge lengths and their reciprocals
    int32_t res[3];
    uint32_t prim_count;
    S extent;        // max(diagonal, largest coordinate magnitude): the scale of the scene
    S spawn_offset;  // distance secondary rays start off a surface (see spawn_offset())
    const uint32_t* cell_start;  // res[0]*res[1]*res[2] + 1 entries
    const uint32_t* items;       // primitive indices
    const Prim<S>* prims;
    const S* poly2d;           // projected polygon vertices (u, v) pairs
    const Vec3<S>* normals;    // 3 per smooth triangle

    uint32_t cell_index(int32_t x, int32_t y, int32_t z) const {
        return static_cast<uint32_t>((z * res[1] + y) * res[0] + x);
    }
};

template <class S>
inline const GridData<S>& grid_data(const void* p) {
    return *static_cast<const GridData<S>*>(p);
}

/// Rays leave a surface from this far off it, along the normal on the side they go to.
/// Hit points carry a rounding error of a few float ulps of their coordinates (at most the
/// scene's extent, max(diagonal, largest coordinate magnitude)), amplified by the intersection
/// formulas (a sphere root: about an ulp of the distance travelled, at most about the
/// diagonal for secondary rays). 2^7 float epsilons of the diagonal is tens of times the
/// second error, 2^4 of the extent several times the first; the offset is the larger. For a
/// scene around the origin (extent = diagonal) that is 2^7 epsilons of the extent, as before;
/// 1e4 from the origin a 17-unit scene gets 0.019 instead of 0.15 units, which had shadow rays
/// start so far off the floor that the shadows near contacts were lost (lmm-stability, scale
/// section). It must also stay small against the smallest features: with 2^10, balls.nff
/// (spheres of radius 0.006 on a floor of 24 units) lost 0.5 % of its reflection rays to the
/// offset (SPD count 174208 against Haines' 175095; 174910 with 2^7). Every path uses the
/// same value so that their pictures match.
inline double spawn_offset_for(double diagonal, double extent) {
    return 1.1920928955078125e-7 * std::max(128.0 * diagonal, 16.0 * extent);
}

}  // namespace lmm::detail
