// Primitives as the kernels see them: one tagged POD per primitive with its derived constants
// precomputed in the path's scalar type S (double for the reference path, float otherwise).
#pragma once
#include <cstdint>

#include "geom/vec3.h"

namespace lmm::detail {

enum PrimKind : uint32_t { prim_sphere = 0, prim_triangle = 1, prim_polygon = 2, prim_box = 3 };

/// No vertex normals for this triangle.
constexpr uint32_t no_normals = 0xffffffffu;

template <class S>
struct Prim {
    // sphere:   a = centre, b = (radius, radius^2, -)
    // triangle: a = v0, b = v1 - v0, c = v2 - v0; first = index of its 3 vertex normals or
    //           no_normals
    // polygon:  a = unit normal (Newell), b = (plane offset d with n.x = d, axis u, axis v),
    //           c = (umin, umax, vmin) bounds, and c2 = vmax; 2D vertices (u,v) dropped of the
    //           dominant normal axis at poly2d[2*first ...], count of them
    // box:      a = min, b = max
    Vec3<S> a, b, c;
    Vec3<S> lo, hi;  // bounding box
    S c2;
    S transmit;  // material T: 0 for an opaque surface
    uint32_t kind;
    uint32_t material;
    uint32_t first;
    uint32_t count;
    uint32_t source_index;  // index within its SceneDesc array (for messages and ids)
};

/// The plane of a planar primitive (polygon or triangle): unit normal *n and offset *d, with
/// n.x = d on the plane. A polygon stores them; a triangle's come from its edges.
template <class S>
inline void plane_of(const Prim<S>& p, Vec3<S>* n, S* d) {
    *n = p.kind == prim_polygon ? p.a : normalize(cross(p.b, p.c));
    *d = p.kind == prim_polygon ? p.b.x : dot(*n, p.a);
}

}  // namespace lmm::detail
