// Node rays of a brick toward one light without the grid (light-mesh build, SPEC formula (1)).
//
// In a scene of a few primitives the 3D-DDA costs more than the primitives themselves: a node
// ray crosses a dozen cells to meet the two or three primitives it could hit at all. So
// light_mesh_compute culls the scene's primitives once per brick and light, keeping those
// that could meet a segment from a point of the brick's box to the light, and tests each
// packet of node rays against those alone:
// - every segment from a point x of the box (centre b, half diagonal delta) to the light L
//   lies within delta of the segment from b to L (the points at the same fraction t of both
//   are t |x - b| <= delta apart), so a primitive whose bounding sphere stays farther than its
//   radius + delta from that segment meets none of them;
// - a planar primitive (a polygon, or a triangle's plane) that has the whole box and the light
//   strictly on one side, by a margin far above rounding, is crossed by none of them.
// The packet then takes every root in (0, dist) of the primitives kept, in their order, which
// is SPEC formula (1) as the grid walk evaluates it. The product of several factors can round
// differently in another order; the direct text is therefore used only when at most one of the
// primitives kept is semitransparent (0 < T < 1): an opaque crossing gives 0 in any order, and
// a product of one T with itself does not depend on where the walk met each crossing. With
// more, or with many primitives, the brick's rays take the grid walk as before.
#pragma once
#include <cmath>
#include <cstdint>

#include "geom/grid_data.h"
#include "kernels/intersect.h"

namespace lmm::detail {

/// Scenes with at most this many primitives cull them per brick and light (the cull is linear
/// in the primitives; past a few dozen the grid walk is the cheaper filter).
constexpr uint32_t direct_node_ray_prims = 32;

/// The cull's view of the scene's primitives, formed once per light-mesh compute: bounding
/// spheres, and planes of the planar ones, as arrays that packets of primitives load. It lives
/// on the compute's stack: 9 arrays of 48 numbers (1.7 KB in floats, 3.5 KB in doubles).
template <class S>
struct NodeRayCull {
    static constexpr int room = direct_node_ray_prims + 16;  // padded to any packet width
    alignas(64) S cx[room], cy[room], cz[room], rho[room];  // bounding spheres
    alignas(64) S nx[room], ny[room], nz[room], d[room];    // planes (n.x = d), planar only
    alignas(64) S planar[room];                             // 1 for a planar primitive, else 0
    uint32_t translucent = 0;  // bit per primitive with 0 < T < 1
    uint32_t count = 0;        // primitives; 0 when there are too many for the cull
    S margin;                  // far above the rounding of a plane offset or a distance

    explicit NodeRayCull(const GridData<S>& g) : margin(S(1e-4) * g.extent) {
        for (int id = 0; id < room; ++id)
            cx[id] = cy[id] = cz[id] = rho[id] = nx[id] = ny[id] = nz[id] = d[id] = planar[id] =
                S(0);
        if (g.prim_count > direct_node_ray_prims) return;
        count = g.prim_count;
        for (uint32_t id = 0; id < count; ++id) {
            const Prim<S>& p = g.prims[id];
            const Vec3<S> c = p.kind == prim_sphere ? p.a : (p.lo + p.hi) * S(0.5);
            const bool is_planar = p.kind == prim_polygon || p.kind == prim_triangle;
            Vec3<S> n(S(0), S(0), S(0));  // planes of the planar primitives only
            S off = S(0);
            if (is_planar) plane_of(p, &n, &off);
            cx[id] = c.x, cy[id] = c.y, cz[id] = c.z;
            rho[id] = p.kind == prim_sphere ? p.b.x : length(p.hi - p.lo) * S(0.5);
            nx[id] = n.x, ny[id] = n.y, nz[id] = n.z;
            d[id] = off;
            planar[id] = is_planar ? S(1) : S(0);
            if (p.transmit > S(0) && p.transmit < S(1)) translucent |= 1u << id;
        }
    }

    /// The primitives kept for one brick box [lo, hi] and light L: their indices in `kept`
    /// (room for direct_node_ray_prims) and their count, or -1 when the grid walk must serve
    /// (too many primitives, or more than one semitransparent one kept). A packet of
    /// primitives at a time, without branches on which pass (those mispredicted).
    template <class Real>
    int keep(const Vec3<S>& lo, const Vec3<S>& hi, const Vec3<S>& L, uint32_t* kept) const {
        constexpr int W = num::lanes<Real>;
        if (count == 0) return -1;
        const Vec3<S> bs = (lo + hi) * S(0.5), hs = (hi - lo) * S(0.5), segs = L - bs;
        const S seg2 = dot(segs, segs), inv_seg2s = seg2 > S(0) ? S(1) / seg2 : S(0);
        const Vec3<Real> b(bs), half(hs), seg(segs), Lv(L);
        const Real inv_seg2(inv_seg2s), slack(length(hs) + margin), mg(margin);
        const Real zero = num::constant<Real>(0.0), one = num::constant<Real>(1.0);
        uint32_t keep_bits = 0;
        for (uint32_t base = 0; base < count; base += uint32_t(W)) {
            const Vec3<Real> c(num::load<Real>(cx + base), num::load<Real>(cy + base),
                               num::load<Real>(cz + base));
            const Vec3<Real> n(num::load<Real>(nx + base), num::load<Real>(ny + base),
                               num::load<Real>(nz + base));
            const Real dd = num::load<Real>(d + base);
            // The nearest point to the centre on the segment b -> L.
            const Real t = num::min(num::max(dot(c - b, seg) * inv_seg2, zero), one);
            const Vec3<Real> off = c - (b + seg * t);
            const Real reach = num::load<Real>(rho + base) + slack;
            const Real mid = dot(n, b) - dd, sl = dot(n, Lv) - dd;
            const Real spread = num::abs(n.x) * half.x + num::abs(n.y) * half.y +
                                num::abs(n.z) * half.z;
            const num::Mask<Real> one_side = ((mid - spread > mg) & (sl > mg)) |
                                             ((mid + spread < -mg) & (sl < -mg));
            const num::Mask<Real> keep = (dot(off, off) <= reach * reach) &
                                         !(one_side & (num::load<Real>(planar + base) > zero));
            keep_bits |= num::bits(keep) << base;
        }
        if (count < 32) keep_bits &= (1u << count) - 1;
        if (__builtin_popcount(keep_bits & translucent) > 1) return -1;
        int n = 0;
        for (uint32_t b = keep_bits; b; b &= b - 1) kept[n++] = uint32_t(__builtin_ctz(b));
        return n;
    }
};

/// Transmittance of node rays (origins x, unit directions d, lengths dist) through the
/// primitives kept[0 .. n): every root in (0, dist) multiplies by the primitive's T. The rule of
/// the grid walk's Transmittance visitor over one span (0, dist); calling that visitor here
/// (its span test t >= 0 on top of t > 0) made the build 8 % slower, so the rule is spelled
/// out once more, and DirectNodeRays.EqualTheGridWalkBitForBit holds the two together.
template <class Real, class S>
Real node_ray_transmittance(const GridData<S>& g, const uint32_t* kept, int n, const Vec3<Real>& x,
                            const Vec3<Real>& d, const Real& dist, const num::Mask<Real>& valid) {
    const Real zero = num::constant<Real>(0.0);
    Real v = num::constant<Real>(1.0);
    for (int k = 0; k < n; ++k) {
        const Prim<S>& p = g.prims[kept[k]];
        const Roots<Real> r = intersect(p, g.poly2d, x, d);
        const Real T(p.transmit);
        const num::Mask<Real> c0 = valid & r.m0 & (r.t0 > zero) & (r.t0 < dist);
        const num::Mask<Real> c1 = valid & r.m1 & (r.t1 > zero) & (r.t1 < dist);
        v = num::select(c0, v * T, v);
        v = num::select(c1, v * T, v);
        // Once every ray is blocked, the other factors cannot change 0 (the nodes under a
        // floor meet its top face first and need none of its other faces).
        if (num::none(valid & (v > zero))) break;
    }
    return v;
}

}  // namespace lmm::detail
