// Ray-primitive intersection for a packet: every root of the ray's line with the primitive's
// surface, so closest-hit, any-hit and transmittance (which counts each crossing) share it.
// Rays: origin o, unit direction d; roots are distances along d. Sphere: geometric solution
// with the discriminant as R^2 - |oc - b d|^2 (no cancellation for distant spheres). Triangle:
// Moeller-Trumbore. Polygon: plane hit, then crossing-number inside test in the plane's 2D
// projection (exact for concave polygons). Box: slab test, entry and exit roots.
#pragma once
#include "geom/prim.h"

/// Forced inlining for the per-primitive tests: called out of line from the traversal loop,
/// the packet of roots goes through memory and each call pays a vzeroupper.
#define LMM_FORCE_INLINE inline __attribute__((always_inline))

namespace lmm::detail {

template <class Real>
struct Roots {
    Real t0, t1;             // t0 <= t1 where both are valid
    num::Mask<Real> m0, m1;  // which lanes have each root
};

template <class Real, class S>
LMM_FORCE_INLINE Roots<Real> intersect_sphere(const Prim<S>& p, const Vec3<Real>& o, const Vec3<Real>& d) {
    const Vec3<Real> oc = o - Vec3<Real>(p.a);
    const Real b = dot(oc, d);
    const Vec3<Real> v = oc - d * b;
    const Real disc = Real(p.b.y) - dot(v, v);
    const num::Mask<Real> hit = disc >= num::constant<Real>(0.0);
    const Real sq = num::sqrt(num::max(disc, num::constant<Real>(0.0)));
    return {-b - sq, -b + sq, hit, hit};
}

template <class Real, class S>
LMM_FORCE_INLINE Roots<Real> intersect_triangle(const Prim<S>& p, const Vec3<Real>& o,
                                      const Vec3<Real>& d) {
    const Vec3<Real> e1(p.b), e2(p.c);
    const Vec3<Real> pv = cross(d, e2);
    const Real det = dot(e1, pv);
    const Real inv = num::constant<Real>(1.0) / det;
    const Vec3<Real> tv = o - Vec3<Real>(p.a);
    const Real u = dot(tv, pv) * inv;
    const Vec3<Real> qv = cross(tv, e1);
    const Real v = dot(d, qv) * inv;
    const Real t = dot(e2, qv) * inv;
    const Real zero = num::constant<Real>(0.0), one = num::constant<Real>(1.0);
    const num::Mask<Real> hit =
        (det != zero) & (u >= zero) & (v >= zero) & ((u + v) <= one);
    return {t, t, hit, num::Mask<Real>(false)};
}

/// Crossing-number test of 2D point (u, v) against the polygon's projected vertices.
template <class Real, class S>
LMM_FORCE_INLINE num::Mask<Real> inside_polygon_2d(const Prim<S>& p, const S* poly2d, const Real& u,
                                         const Real& v) {
    const S* q = poly2d + 2 * p.first;
    num::Mask<Real> inside(false);
    S pu = q[2 * (p.count - 1)], pv = q[2 * (p.count - 1) + 1];
    for (uint32_t k = 0; k < p.count; ++k) {
        const S cu = q[2 * k], cv = q[2 * k + 1];
        // Edge (p -> c) straddles the horizontal line through v (half-open in v, so a vertex
        // on the line counts once), and crosses it to the right of u.
        if (cv != pv) {
            const num::Mask<Real> straddle = num::mask_xor(Real(cv) > v, Real(pv) > v);
            const Real ux = Real(pu) + (v - Real(pv)) * Real((cu - pu) / (cv - pv));
            inside = num::mask_xor(inside, straddle & (u < ux));
        }
        pu = cu;
        pv = cv;
    }
    return inside;
}

template <class Real, class S>
inline Real axis_of(const Vec3<Real>& x, S axis) {
    return axis == S(0) ? x.x : (axis == S(1) ? x.y : x.z);
}

template <class Real, class S>
LMM_FORCE_INLINE Roots<Real> intersect_polygon(const Prim<S>& p, const S* poly2d, const Vec3<Real>& o,
                                     const Vec3<Real>& d) {
    const Vec3<Real> n(p.a);
    const Real dn = dot(n, d);
    const Real t = (Real(p.b.x) - dot(n, o)) / dn;
    const Vec3<Real> x = o + d * t;
    const Real u = axis_of(x, p.b.y), v = axis_of(x, p.b.z);
    num::Mask<Real> hit = (dn != num::constant<Real>(0.0)) & (u >= Real(p.c.x)) &
                          (u <= Real(p.c.y)) & (v >= Real(p.c.z)) & (v <= Real(p.c2));
    if (num::any(hit)) hit = hit & inside_polygon_2d(p, poly2d, u, v);
    return {t, t, hit, num::Mask<Real>(false)};
}

template <class Real, class S>
LMM_FORCE_INLINE Roots<Real> intersect_box(const Prim<S>& p, const Vec3<Real>& o, const Vec3<Real>& d) {
    const Real one = num::constant<Real>(1.0);
    const Vec3<Real> inv(one / d.x, one / d.y, one / d.z);
    const Vec3<Real> ta = mul(Vec3<Real>(p.a) - o, inv), tb = mul(Vec3<Real>(p.b) - o, inv);
    const Vec3<Real> lo = vmin(ta, tb), hi = vmax(ta, tb);
    const Real t0 = num::max(num::max(lo.x, lo.y), lo.z);
    const Real t1 = num::min(num::min(hi.x, hi.y), hi.z);
    const num::Mask<Real> hit = t0 <= t1;
    return {t0, t1, hit, hit};
}

/// All roots of one primitive, by a switch on its tag (no virtual call per ray).
template <class Real, class S>
LMM_FORCE_INLINE Roots<Real> intersect(const Prim<S>& p, const S* poly2d, const Vec3<Real>& o,
                             const Vec3<Real>& d) {
    switch (p.kind) {
        case prim_sphere: return intersect_sphere(p, o, d);
        case prim_triangle: return intersect_triangle(p, o, d);
        case prim_polygon: return intersect_polygon(p, poly2d, o, d);
        default: return intersect_box(p, o, d);
    }
}

}  // namespace lmm::detail
