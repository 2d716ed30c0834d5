// Packet traversal of the uniform grid by 3D-DDA (Amanatides & Woo 1987), every lane with its
// own cell. Each step takes the cell of the first active lane, intersects the lanes that stand
// in that same cell with the cell's primitives, and advances those lanes by one cell; lanes in
// other cells wait for their turn. Coherent packets thus visit each cell once; a packet of one
// lane is the textbook DDA. The visitor decides what a root means (closest hit, any hit,
// transmittance) and when a lane is finished; it is told the lane's cell span [t_enter, t_exit)
// so that a primitive listed in several cells is counted once per crossing.
//
// Divergent packets: when the lanes spread over many cells, a packet step serves few lanes
// at the cost of all. After a few steps the traversal measures how many lanes a step served
// on average; below an eighth of the packet it finishes each remaining lane on its own (the
// same text with one lane), resuming at the start of the lane's current cell.
#pragma once
#include "geom/grid_data.h"
#include "kernels/intersect.h"

namespace lmm::detail {

/// Lane numbers 0, 1, 2, ...: masks the tail of a partial packet.
template <class Real>
inline Real lane_ids() {
    alignas(64) num::Scalar<Real> ids[64];
    for (int i = 0; i < num::lanes<Real>; ++i) ids[i] = num::Scalar<Real>(i);
    return num::load<Real>(ids);
}

/// x with lane i replaced by v.
template <class Real>
inline Real set_lane_value(const Real& x, int i, num::Scalar<Real> v) {
    return num::select(lane_ids<Real>() == Real(num::Scalar<Real>(i)), Real(v), x);
}

template <class Real, class S, class Visitor>
void finish_lanes(const GridData<S>& g, const Vec3<Real>& o, const Vec3<Real>& d,
                  const Real& t_max, const Real& t_from, uint32_t lanes, Visitor& vis);

/// Steps a packet takes before its lanes-per-step average is judged (below an eighth of the
/// packet it goes lane by lane).
constexpr int divergence_steps = 8;

/// Cells with at least this many entries have their primitives culled against the box of
/// the packet's segments in the cell before the intersection tests (packets only).
constexpr uint32_t cull_min_entries = 2;

template <class Real, class S, class Visitor>
inline void traverse(const GridData<S>& g, const Vec3<Real>& o, const Vec3<Real>& d,
                     const Real& t_max, num::Mask<Real> active, Visitor& vis,
                     const Real& t_min = num::constant<Real>(0.0)) {
    using M = num::Mask<Real>;
    const Real zero = num::constant<Real>(0.0), one = num::constant<Real>(1.0);
    // Axis-parallel rays: a tiny positive component keeps the DDA arithmetic finite; it moves
    // the boundary crossings of that axis beyond any t the ray reaches.
    const Real tiny = num::constant<Real>(1e-30);
    const Vec3<Real> dd(num::select(num::abs(d.x) < tiny, tiny, d.x),
                        num::select(num::abs(d.y) < tiny, tiny, d.y),
                        num::select(num::abs(d.z) < tiny, tiny, d.z));
    const Vec3<Real> inv(one / dd.x, one / dd.y, one / dd.z);
    const Vec3<Real> ta = mul(Vec3<Real>(g.bmin) - o, inv), tb = mul(Vec3<Real>(g.bmax) - o, inv);
    const Vec3<Real> lo = vmin(ta, tb), hi = vmax(ta, tb);
    const Real t_in = num::max(num::max(num::max(lo.x, lo.y), lo.z), t_min);
    const Real t_out = num::min(num::min(num::min(hi.x, hi.y), hi.z), t_max);
    active = active & (t_in <= t_out);
    if (num::none(active)) return;

    const Vec3<Real> p = o + d * t_in;
    const Vec3<Real> res(Real(S(g.res[0])), Real(S(g.res[1])), Real(S(g.res[2])));
    const Vec3<Real> last = res - Vec3<Real>(one, one, one);
    Vec3<Real> cell =
        vmin(vmax(Vec3<Real>(num::floor((p.x - Real(g.bmin.x)) * Real(g.inv_cell.x)),
                             num::floor((p.y - Real(g.bmin.y)) * Real(g.inv_cell.y)),
                             num::floor((p.z - Real(g.bmin.z)) * Real(g.inv_cell.z))),
                  Vec3<Real>(zero, zero, zero)),
             last);
    const M px = dd.x > zero, py = dd.y > zero, pz = dd.z > zero;
    const Vec3<Real> step(num::select(px, one, -one), num::select(py, one, -one),
                          num::select(pz, one, -one));
    const Vec3<Real> up(num::select(px, one, zero), num::select(py, one, zero),
                        num::select(pz, one, zero));
    Vec3<Real> t_next = mul(Vec3<Real>(g.bmin) + mul(cell + up, Vec3<Real>(g.cell)) - o, inv);
    const Vec3<Real> t_delta = mul(Vec3<Real>(g.cell), Vec3<Real>(num::abs(inv.x),
                                                                  num::abs(inv.y),
                                                                  num::abs(inv.z)));
    // The first cell's span starts at t_min, not at the grid entry t_in: a ray from outside
    // the grid (a light-mesh node beside a polygon on the scene's bounding box) meets that
    // polygon at the entry, and its root and t_in round apart; no primitive lies before it.
    Real t_enter = t_min;
    uint32_t steps = 0, lanes_served = 0;

    for (;;) {
        const uint32_t lanes_left = num::bits(active);
        if (!lanes_left) break;
        if constexpr (num::lanes<Real> > 1) {
            if (steps >= uint32_t(divergence_steps) &&
                8 * lanes_served < steps * uint32_t(num::lanes<Real>)) {
                finish_lanes(g, o, d, t_max, t_enter, lanes_left, vis);
                return;
            }
        }
        const int first = __builtin_ctz(lanes_left);
        const S cx = num::lane(cell.x, first), cy = num::lane(cell.y, first),
                cz = num::lane(cell.z, first);
        const M same = active & (cell.x == Real(cx)) & (cell.y == Real(cy)) & (cell.z == Real(cz));
        const Real t_exit = num::min(num::min(t_next.x, t_next.y), num::min(t_next.z, t_out));
        // The axis each lane steps along next, and whether that step leaves the grid (or the
        // segment ends here): the lane's last cell. Its span reaches to t_max, so a crossing
        // on the grid's exit face (a polygon on the scene's bounding box; t_next and t_out
        // round differently) is counted there rather than lost between cells.
        const M ax = (t_next.x <= t_next.y) & (t_next.x <= t_next.z);
        const M ay = (!ax) & (t_next.y <= t_next.z);
        const M az = (!ax) & (!ay);
        const Vec3<Real> next(num::select(ax, cell.x + step.x, cell.x),
                              num::select(ay, cell.y + step.y, cell.y),
                              num::select(az, cell.z + step.z, cell.z));
        const M next_outside = (next.x < zero) | (next.y < zero) | (next.z < zero) |
                               (next.x > last.x) | (next.y > last.y) | (next.z > last.z);
        const M last_cell = next_outside | (t_exit >= t_out);
        const Real t_span = num::select(last_cell, t_max, t_exit);

        const uint32_t c = g.cell_index(int32_t(cx), int32_t(cy), int32_t(cz));
        const uint32_t k0 = g.cell_start[c], k1 = g.cell_start[c + 1];
        bool culled = false;
        if constexpr (num::lanes<Real> > 1) {
            // Packet cull: the box of the served lanes' segments [t_enter, t_exit] in this
            // cell (grown by the grid's margin); a primitive whose box misses it cannot be met
            // by any of them. Worth its reductions only on cells with several entries.
            if (k1 - k0 >= cull_min_entries) {
                const Real big = num::infinity<Real>();
                const Vec3<Real> a = o + d * t_enter, b = o + d * t_exit;
                const Vec3<Real> lo = vmin(a, b), hi = vmax(a, b);
                const S m = S(1e-6) * g.extent;
                const Vec3<S> slo(num::reduce_min(num::select(same, lo.x, big)) - m,
                                  num::reduce_min(num::select(same, lo.y, big)) - m,
                                  num::reduce_min(num::select(same, lo.z, big)) - m);
                const Vec3<S> shi(num::reduce_max(num::select(same, hi.x, -big)) + m,
                                  num::reduce_max(num::select(same, hi.y, -big)) + m,
                                  num::reduce_max(num::select(same, hi.z, -big)) + m);
                culled = true;
                for (uint32_t k = k0; k < k1; ++k) {
                    const uint32_t id = g.items[k];
                    const Prim<S>& prim = g.prims[id];
                    if (prim.lo.x > shi.x || prim.hi.x < slo.x || prim.lo.y > shi.y ||
                        prim.hi.y < slo.y || prim.lo.z > shi.z || prim.hi.z < slo.z)
                        continue;
                    vis.visit(intersect(prim, g.poly2d, o, d), prim, id, same, t_enter, t_span);
                }
            }
        }
        if (!culled)
            for (uint32_t k = k0; k < k1; ++k) {
                const uint32_t id = g.items[k];
                const Prim<S>& prim = g.prims[id];
                vis.visit(intersect(prim, g.poly2d, o, d), prim, id, same, t_enter, t_span);
            }

        ++steps;
        lanes_served += uint32_t(__builtin_popcount(num::bits(same)));
        const M finished = vis.done(t_exit) | last_cell;
        active = active & !(same & finished);
        const M adv = same & active;
        cell = Vec3<Real>(num::select(adv, next.x, cell.x), num::select(adv, next.y, cell.y),
                          num::select(adv, next.z, cell.z));
        t_next = Vec3<Real>(num::select(adv & ax, t_next.x + t_delta.x, t_next.x),
                            num::select(adv & ay, t_next.y + t_delta.y, t_next.y),
                            num::select(adv & az, t_next.z + t_delta.z, t_next.z));
        t_enter = num::select(adv, t_exit, t_enter);
    }
}

/// Closest hit in (0, t_max): t and primitive index (as a number; -1 for none).
template <class Real>
struct ClosestHit {
    Real t, prim;
    template <class S>
    void visit(const Roots<Real>& r, const Prim<S>&, uint32_t id, const num::Mask<Real>& lanes,
               const Real&, const Real&) {
        const Real zero = num::constant<Real>(0.0);
        const num::Mask<Real> h0 = lanes & r.m0 & (r.t0 > zero) & (r.t0 < t);
        t = num::select(h0, r.t0, t);
        const num::Mask<Real> h1 = lanes & r.m1 & (r.t1 > zero) & (r.t1 < t);
        t = num::select(h1, r.t1, t);
        prim = num::select(h0 | h1, Real(num::Scalar<Real>(id)), prim);
    }
    num::Mask<Real> done(const Real& t_exit) const { return t <= t_exit; }
    ClosestHit<num::Scalar<Real>> lane(int i) const { return {num::lane(t, i), num::lane(prim, i)}; }
    void set_lane(int i, const ClosestHit<num::Scalar<Real>>& h) {
        t = set_lane_value(t, i, h.t);
        prim = set_lane_value(prim, i, h.prim);
    }
};

/// Any crossing in (0, t_max): the segment is blocked (opaque or not).
template <class Real>
struct AnyHit {
    Real t_max;
    num::Mask<Real> hit;
    template <class S>
    void visit(const Roots<Real>& r, const Prim<S>&, uint32_t, const num::Mask<Real>& lanes,
               const Real&, const Real&) {
        const Real zero = num::constant<Real>(0.0);
        hit = hit | (lanes & r.m0 & (r.t0 > zero) & (r.t0 < t_max)) |
              (lanes & r.m1 & (r.t1 > zero) & (r.t1 < t_max));
    }
    num::Mask<Real> done(const Real&) const { return hit; }
    AnyHit<num::Scalar<Real>> lane(int i) const { return {num::lane(t_max, i), false}; }
    void set_lane(int i, const AnyHit<num::Scalar<Real>>& h) {
        if (h.hit) hit = hit | (lane_ids<Real>() == Real(num::Scalar<Real>(i)));
    }
};

/// Product of T over every crossing in (0, t_max), SPEC formula (1): 0 behind an opaque
/// surface. A crossing counts in the cell whose span holds it, so once.
template <class Real>
struct Transmittance {
    Real v;
    template <class S>
    void visit(const Roots<Real>& r, const Prim<S>& p, uint32_t, const num::Mask<Real>& lanes,
               const Real& t_enter, const Real& t_exit) {
        const Real zero = num::constant<Real>(0.0), T(p.transmit);
        const num::Mask<Real> c0 = lanes & r.m0 & (r.t0 > zero) & (r.t0 >= t_enter) &
                                   (r.t0 < t_exit);
        const num::Mask<Real> c1 = lanes & r.m1 & (r.t1 > zero) & (r.t1 >= t_enter) &
                                   (r.t1 < t_exit);
        v = num::select(c0, v * T, v);
        v = num::select(c1, v * T, v);
    }
    num::Mask<Real> done(const Real&) const { return v == num::constant<Real>(0.0); }
    Transmittance<num::Scalar<Real>> lane(int i) const { return {num::lane(v, i)}; }
    void set_lane(int i, const Transmittance<num::Scalar<Real>>& h) {
        v = set_lane_value(v, i, h.v);
    }
};

template <class Real, class S, class Visitor>
void finish_lanes(const GridData<S>& g, const Vec3<Real>& o, const Vec3<Real>& d,
                  const Real& t_max, const Real& t_from, uint32_t lanes, Visitor& vis) {
    for (; lanes; lanes &= lanes - 1) {
        const int i = __builtin_ctz(lanes);
        auto one = vis.lane(i);
        traverse<S>(g, lane(o, i), lane(d, i), num::lane(t_max, i), true, one,
                    num::lane(t_from, i));
        vis.set_lane(i, one);
    }
}

template <class Real, class S>
inline ClosestHit<Real> closest_hit(const GridData<S>& g, const Vec3<Real>& o,
                                    const Vec3<Real>& d, const Real& t_max,
                                    const num::Mask<Real>& valid) {
    ClosestHit<Real> h{t_max, num::constant<Real>(-1.0)};
    traverse(g, o, d, t_max, valid, h);
    return h;
}

template <class Real, class S>
inline num::Mask<Real> occluded(const GridData<S>& g, const Vec3<Real>& o, const Vec3<Real>& d,
                                const Real& t_max, const num::Mask<Real>& valid) {
    AnyHit<Real> h{t_max, num::Mask<Real>(false)};
    traverse(g, o, d, t_max, valid, h);
    return h.hit;
}

template <class Real, class S>
inline Real transmittance(const GridData<S>& g, const Vec3<Real>& o, const Vec3<Real>& d,
                          const Real& t_max, const num::Mask<Real>& valid) {
    Transmittance<Real> h{num::constant<Real>(1.0)};
    traverse(g, o, d, t_max, valid, h);
    return h.v;
}

}  // namespace lmm::detail
