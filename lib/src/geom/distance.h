// Distance from a point to a primitive's surface (cold code: the light mesh's node set).
// Triangle: closest point by Voronoi regions (Ericson, Real-Time Collision Detection 5.1.5).
// Polygon: the plane distance where the point projects inside, else the nearest edge.
#pragma once
#include <cmath>
#include <limits>

#include "geom/grid_data.h"
#include "lmm/scene.h"
#include "kernels/intersect.h"

namespace lmm::detail {

template <class S>
inline S distance_to_segment(const Vec3<S>& p, const Vec3<S>& a, const Vec3<S>& b) {
    const Vec3<S> ab = b - a;
    const S l2 = dot(ab, ab);
    S t = l2 > S(0) ? dot(p - a, ab) / l2 : S(0);
    t = t < S(0) ? S(0) : (t > S(1) ? S(1) : t);
    return length(p - (a + ab * t));
}

template <class S>
inline S distance_to_triangle(const Vec3<S>& p, const Vec3<S>& a, const Vec3<S>& b,
                              const Vec3<S>& c) {
    const Vec3<S> n = cross(b - a, c - a);
    const S nn = dot(n, n);
    const S s = dot(p - a, n) / nn;
    const Vec3<S> q = p - n * s;  // projection onto the plane
    const S e0 = dot(cross(b - a, q - a), n), e1 = dot(cross(c - b, q - b), n),
            e2 = dot(cross(a - c, q - c), n);
    if (e0 >= S(0) && e1 >= S(0) && e2 >= S(0)) return std::fabs(s) * std::sqrt(nn);
    const S d0 = distance_to_segment(p, a, b), d1 = distance_to_segment(p, b, c),
            d2 = distance_to_segment(p, c, a);
    return std::fmin(d0, std::fmin(d1, d2));
}

template <class S>
inline Vec3<S> polygon_vertex(const SceneDesc& s, const Prim<S>& p, uint32_t k) {
    const Float3& v = s.polygon_vertices[s.polygons[p.source_index].first + k];
    return {S(v.x), S(v.y), S(v.z)};
}

/// Whether x projects inside polygon p (along its dominant normal axis). It depends on x's u
/// and v coordinates only, so the light mesh build shares it among the nodes of a brick that
/// differ in the dropped axis alone.
template <class S>
inline bool projects_inside_polygon(const GridData<S>& g, const Prim<S>& p, const Vec3<S>& x) {
    return inside_polygon_2d(p, g.poly2d, axis_of(x, p.b.y), axis_of(x, p.b.z));
}

/// Distance to polygon p, given projects_inside_polygon(g, p, x).
template <class S>
inline S distance_to_polygon(const SceneDesc& s, const Prim<S>& p, const Vec3<S>& x,
                             bool inside) {
    if (inside) return std::fabs(dot(p.a, x) - p.b.x);
    S best = std::numeric_limits<S>::max();
    Vec3<S> prev = polygon_vertex(s, p, p.count - 1);
    for (uint32_t k = 0; k < p.count; ++k) {
        const Vec3<S> cur = polygon_vertex(s, p, k);
        best = std::fmin(best, distance_to_segment(x, prev, cur));
        prev = cur;
    }
    return best;
}

template <class S>
inline S distance_to_prim(const GridData<S>& g, const SceneDesc& s, const Prim<S>& p,
                          const Vec3<S>& x) {
    switch (p.kind) {
        case prim_sphere: return std::fabs(length(x - p.a) - p.b.x);
        case prim_triangle: return distance_to_triangle(x, p.a, p.a + p.b, p.a + p.c);
        case prim_polygon: return distance_to_polygon(s, p, x, projects_inside_polygon(g, p, x));
        default: {
            // Outside: distance to the box; inside: to the nearest face.
            S out2 = 0, in = std::numeric_limits<S>::max();
            const S xs[3] = {x.x, x.y, x.z}, lo[3] = {p.a.x, p.a.y, p.a.z},
                    hi[3] = {p.b.x, p.b.y, p.b.z};
            bool inside = true;
            for (int k = 0; k < 3; ++k) {
                const S e = std::fmax(lo[k] - xs[k], xs[k] - hi[k]);
                if (e > S(0)) out2 += e * e, inside = false;
                in = std::fmin(in, std::fmin(xs[k] - lo[k], hi[k] - xs[k]));
            }
            return inside ? in : std::sqrt(out2);
        }
    }
}

}  // namespace lmm::detail
