// Node certificates: an exact shortcut of D(P) that spares the group probe its brick walk.
//
// A stored node x is certified when exactly one primitive p comes within r + 3 spawn offsets
// of it (by bounding box, and for a sphere by its centre) and every stored node y within 2r
// of x that is not clearly on the other side of p's surface (the other side of its plane, or
// the other of inside and outside a sphere or box) stores x's bytes. Let P be a point on its
// own primitive (flat shaded or a convex solid) and x a node of D(P) that is certified. P lies
// within r of x, so its primitive is the one p. Every candidate of P lies within r of P, so
// within 2r of x, and on P's side of p: in front of P's tangent plane, which for a plane is
// p's side and for a convex solid its outside; from inside a solid D(P) holds inside nodes
// only (p blocks the rest). So all of D(P) stores x's bytes and vbar = q(x) / 255, bit for bit
// the literal mean: one visible node settles P, without the walk over the bricks around it.
//
// And x is visible from P: the segment from P's offset origin to x lies within r + spawn
// offset of x (both its ends do, and a ball is convex), so only a primitive that comes that
// near could block it, and that is p alone, which cannot (OwnMode: a plane or the outside of a
// convex solid does not block nodes in front of P; from inside a solid, only inside nodes are
// candidates). A certified node needs no segment test and its point no near-primitive list.
//
// Certificates are filled lazily, a brick at a time, by the render thread that first asks
// for a node of the brick: a 2-bit state per brick (empty, busy, done; atomic, 16 bricks to a
// 32-bit word) and a bit per stored node, in the light mesh block (LightMeshData).
// Certificates read the bytes of the bricks around, so light_mesh_compute empties the states
// of the bricks it computes, and a render needs every brick computed (as it does anyway). A
// thread that finds a brick busy does without.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include "geom/grid_data.h"
#include "geom/light_mesh_data.h"

namespace lmm::detail {

/// Whether p's surface has two sides a certificate can use: planar and flat shaded, or a
/// convex solid. A smooth-shaded triangle's tangent planes are not its plane.
template <class S>
inline bool has_sides(const Prim<S>& p) {
    return !(p.kind == prim_triangle && p.first != no_normals);
}

/// Signed side of points relative to p: distance from its plane, from a sphere's surface, or
/// to a box's surface (negative inside). Works on numbers and on packets.
template <class S>
struct SurfaceSide {
    const Prim<S>* p = nullptr;
    Vec3<S> n{S(0), S(0), S(0)};  // planar: unit normal and offset, n.x = d on the plane
    S d = S(0);

    SurfaceSide() = default;
    explicit SurfaceSide(const Prim<S>& prim) : p(&prim) {
        if (prim.kind == prim_polygon || prim.kind == prim_triangle) plane_of(prim, &n, &d);
    }
    template <class Real>
    Real operator()(const Vec3<Real>& y) const {
        const Real zero = num::constant<Real>(0.0);
        switch (p->kind) {
            case prim_sphere:
                return length(y - Vec3<Real>(p->a)) - Real(p->b.x);
            case prim_box: {
                const Vec3<Real> a(p->a), b(p->b);
                const Vec3<Real> in = vmin(y - a, b - y);
                const Real inset = num::min(in.x, num::min(in.y, in.z));
                const Vec3<Real> out = vmax(vmax(a - y, y - b), Vec3<Real>(zero, zero, zero));
                return num::select(inset > zero, -inset, length(out));
            }
            default:
                return dot(y, Vec3<Real>(n)) - Real(d);
        }
    }
    /// Bounds [lo, hi] of the side over the box [b0, b1] (loose where that is cheaper).
    [[gnu::always_inline]] void range(const Vec3<S>& b0, const Vec3<S>& b1, S* lo, S* hi) const {
        const S inf = std::numeric_limits<S>::infinity();
        const Vec3<S> zero(S(0), S(0), S(0));
        switch (p->kind) {
            case prim_sphere:
                *lo = length(vmax(vmax(b0 - p->a, p->a - b1), zero)) - p->b.x;
                *hi = length(vmax(b1 - p->a, p->a - b0)) - p->b.x;
                return;
            case prim_box: {
                *lo = -inf, *hi = inf;
                const Vec3<S> gap = vmax(vmax(p->a - b1, b0 - p->b), zero);
                if (gap.x > S(0) || gap.y > S(0) || gap.z > S(0)) {
                    *lo = length(gap);  // wholly outside
                    return;
                }
                const Vec3<S> in = vmin(b0 - p->a, p->b - b1);
                const S inset = std::min(in.x, std::min(in.y, in.z));
                if (inset > S(0)) *hi = -inset;  // wholly inside
                return;
            }
            default: {
                S l = -d, h = -d;
                for (int a = 0; a < 3; ++a) {
                    const S u = b0[a] * n[a], v = b1[a] * n[a];
                    l += std::min(u, v), h += std::max(u, v);
                }
                *lo = l, *hi = h;
                return;
            }
        }
    }
};

/// Side tolerance: far above the float rounding of points on a surface and of node positions,
/// far below eps (no stored node lies that close to a surface).
template <class S>
inline S certificate_tolerance(const LightMeshData<S>& lm) {
    S mag = lm.r;
    for (int a = 0; a < 3; ++a)
        mag = std::max(mag, std::max(std::fabs(lm.origin[a]),
                                     std::fabs(lm.origin[a] + lm.h * S(lm.dims[a]))));
    return S(1.0 / 1024) * lm.r + S(1e-5) * mag;
}

/// Bricks on each side of a brick whose nodes may lie within 2r (plus tolerance) of its own:
/// a node offset of at most R / h steps from local coordinates 0..3.
template <class S>
inline int32_t certificate_reach(const LightMeshData<S>& lm) {
    const S R = S(2) * lm.r + certificate_tolerance(lm);
    return (3 + int32_t(std::floor(R / lm.h))) / 4;
}

/// Position of node slot s (node bit order) of brick (bi, bj, bk).
template <class S>
inline Vec3<S> slot_position(const LightMeshData<S>& lm, int32_t bi, int32_t bj, int32_t bk,
                             int s) {
    return lm.node(4 * bi + (s & 3), 4 * bj + ((s >> 2) & 3), 4 * bk + (s >> 4));
}

/// Clears the certificate bits of used brick ub's nodes: the range [first, first + n) of node
/// indices, a word at a time (other bricks' nodes may share the first and last word).
template <class S>
void clear_node_bits(const LightMeshData<S>& lm, uint32_t ub) {
    const uint32_t first = lm.node_first[ub];
    const uint32_t end = first + uint32_t(__builtin_popcountll(lm.node_mask[ub]));
    for (uint32_t w = first >> 5; w <= (end - 1) >> 5; ++w) {
        const uint32_t lo = std::max(first, w << 5) - (w << 5);
        const uint32_t hi = std::min(end, (w + 1) << 5) - (w << 5);  // 1..32
        const uint32_t bits =
            (hi == 32 ? ~uint32_t(0) : (uint32_t(1) << hi) - 1) & ~((uint32_t(1) << lo) - 1);
        atomic::fetch_and(&lm.cert_bits[w], ~bits);
    }
}

/// Sets the certificate bits of the nodes of used brick ub whose slots are in `slots`, one
/// atomic or per word.
template <class S>
void set_node_bits(const LightMeshData<S>& lm, uint32_t ub, uint64_t slots) {
    const uint64_t mask = lm.node_mask[ub];
    const uint32_t first = lm.node_first[ub];
    uint32_t word = 0, acc = 0;
    for (uint64_t b = slots & mask; b; b &= b - 1) {
        const uint32_t idx =
            first + uint32_t(__builtin_popcountll(mask & ((b & (~b + 1)) - 1)));
        if (acc && (idx >> 5) != word) atomic::fetch_or(&lm.cert_bits[word], acc), acc = 0;
        word = idx >> 5;
        acc |= uint32_t(1) << (idx & 31);
    }
    if (acc) atomic::fetch_or(&lm.cert_bits[word], acc);
}

/// Computes the certificates of used brick ub (its bits in cert_bits; see the top of file).
template <class Real, class S>
void certify_brick(const GridData<S>& g, const LightMeshData<S>& lm, uint32_t ub) {
    constexpr int max_keys = 4;
    const S tol = certificate_tolerance(lm);
    // near_r: the reach of a segment to a node (near_radius) with the tolerance.
    const S R = S(2) * lm.r + tol, R2 = R * R, near_r = near_radius(g, lm) + tol;
    const uint32_t L = lm.lights;
    int32_t bc[3];
    lm.brick_xyz(ub, &bc[0], &bc[1], &bc[2]);
    // Slots of `want` in brick (bi, bj, bk) whose positions pass a packet test.
    auto passing = [&lm](int32_t bi, int32_t bj, int32_t bk, uint64_t want, auto&& test) {
        return brick_pass_bits<Real>(lm, bi, bj, bk, want, test,
                                     [](const Vec3<Real>&, int, uint32_t) {});
    };
    const uint64_t mask = lm.node_mask[ub];
    const Vec3<S> zero(S(0), S(0), S(0));
    // The primitives near the brick, then the slots with exactly one of them within r.
    const Vec3<S> box0 = slot_position(lm, bc[0], bc[1], bc[2], 0);
    const Vec3<S> box1 = slot_position(lm, bc[0], bc[1], bc[2], 63);
    uint32_t ids[max_near];
    const int count = near_primitives(g, box0, box1, near_r, ~0u, true, ids);
    if (count <= 0) return;
    uint64_t once = 0, twice = 0, slot_of[max_near];
    for (int i = 0; i < count; ++i) {
        const Prim<S>& p = g.prims[ids[i]];
        const Real r2(near_r * near_r), lim(near_r + p.b.x);
        slot_of[i] = passing(bc[0], bc[1], bc[2], mask, [&](const Vec3<Real>& x) {
            const Real zr = num::constant<Real>(0.0);
            const Vec3<Real> gap =
                vmax(vmax(Vec3<Real>(p.lo) - x, x - Vec3<Real>(p.hi)), Vec3<Real>(zr, zr, zr));
            num::Mask<Real> m = dot(gap, gap) <= r2;
            if (p.kind == prim_sphere) m = m & (length(x - Vec3<Real>(p.a)) <= lim);
            return m;
        });
        twice |= once & slot_of[i];
        once |= slot_of[i];
    }
    const uint64_t single = once & ~twice;
    // Keys: (primitive, side, bytes) of the brick's certifiable nodes.
    struct Key {
        SurfaceSide<S> side_of;
        int side;
        const uint8_t* q;
        uint64_t live;   // slots of the key's nodes not struck yet
        Vec3<S> lo, hi;  // box of the key's nodes
    };
    Key keys[max_keys];
    int nkeys = 0;
    const uint8_t* q0 = lm.q + size_t(lm.node_first[ub]) * L;
    // The nodes `slots` (all with bytes q) join the key (side_of, side, q).
    auto join = [&](const SurfaceSide<S>& side_of, int side, const uint8_t* q, uint64_t slots) {
        int k = 0;
        while (k < nkeys && !(keys[k].side_of.p == side_of.p && keys[k].side == side &&
                              same_bytes(keys[k].q, q, L)))
            ++k;
        // The box of the slots, from the coordinates they use along each axis.
        uint32_t occ[3];
        slot_occupancy(slots, occ);
        const Vec3<S> lo = lm.node(4 * bc[0] + __builtin_ctz(occ[0]),
                                   4 * bc[1] + __builtin_ctz(occ[1]),
                                   4 * bc[2] + __builtin_ctz(occ[2]));
        const Vec3<S> hi = lm.node(4 * bc[0] + 31 - __builtin_clz(occ[0]),
                                   4 * bc[1] + 31 - __builtin_clz(occ[1]),
                                   4 * bc[2] + 31 - __builtin_clz(occ[2]));
        if (k == nkeys) {
            if (nkeys == max_keys) return;
            keys[k].side_of = side_of, keys[k].side = side, keys[k].q = q;
            keys[k].live = 0, keys[k].lo = lo, keys[k].hi = hi;
            ++nkeys;
        }
        keys[k].live |= slots;
        keys[k].lo = vmin(keys[k].lo, lo), keys[k].hi = vmax(keys[k].hi, hi);
    };
    const uint32_t cls0 = lm.brick_class[ub];
    const uint64_t in_a = lm.class_a[ub];
    const bool b_uniform = (cls0 >> 30) & 1u;
    const uint8_t* qb = q0 + size_t((cls0 >> 24) & 63u) * L;
    for (int i = 0; i < count; ++i) {
        const uint64_t own = slot_of[i] & single;
        if (!own || !has_sides(g.prims[ids[i]])) continue;
        const SurfaceSide<S> side_of(g.prims[ids[i]]);
        const uint64_t pos = passing(bc[0], bc[1], bc[2], own, [&](const Vec3<Real>& x) {
            return side_of(x) > Real(tol);
        });
        const uint64_t neg = passing(bc[0], bc[1], bc[2], own, [&](const Vec3<Real>& x) {
            return side_of(x) < Real(-tol);
        });
        // The nodes join their keys in slot order, as wholes where they share bytes by class
        // (brick_summary: class A has the first node's bytes, class B its first node's when
        // uniform); the lowest node of a whole decides, as it would one node at a time.
        for (uint64_t todo = pos | neg; todo;) {
            const int s = __builtin_ctzll(todo);
            const uint64_t bit = uint64_t(1) << s;
            const int side = (pos & bit) ? 1 : -1;
            const uint64_t on_side = side > 0 ? pos : neg;
            uint64_t slots = bit;
            const uint8_t* q = qb;
            if (in_a & bit) slots = on_side & in_a, q = q0;
            else if (b_uniform) slots = on_side & ~in_a;
            else q = q0 + size_t(__builtin_popcountll(mask & (bit - 1))) * L;
            join(side_of, side, q, slots);
            todo &= ~slots;
        }
    }
    uint32_t open = (1u << nkeys) - 1;  // keys with live nodes
    // Strikes the live nodes of key k within R of y.
    auto strike = [&](int k, const Vec3<S>& y) {
        Key& key = keys[k];
        const Vec3<Real> yv(y);
        const Real r2(R2);
        key.live &= ~passing(bc[0], bc[1], bc[2], key.live, [&](const Vec3<Real>& x) {
            const Vec3<Real> dv = x - yv;
            return dot(dv, dv) <= r2;
        });
        if (!key.live) open &= ~(1u << k);
    };
    const int32_t reach = certificate_reach(lm);
    // Neighbour bricks by rings of growing Chebyshev distance, so that keys close early.
    for (int32_t ring = 0; ring <= reach && open; ++ring)
        for (int32_t dk = -ring; dk <= ring && open; ++dk)
            for (int32_t dj = -ring; dj <= ring && open; ++dj)
                for (int32_t di = -ring; di <= ring && open; ++di) {
                    if (std::max(std::abs(di), std::max(std::abs(dj), std::abs(dk))) != ring)
                        continue;
                    const int32_t bi = bc[0] + di, bj = bc[1] + dj, bk = bc[2] + dk;
                    if (bi < 0 || bj < 0 || bk < 0 || bi >= lm.bdims[0] || bj >= lm.bdims[1] ||
                        bk >= lm.bdims[2])
                        continue;
                    const int64_t found = lm.find_brick(bi, bj, bk);
                    if (found < 0) continue;
                    const uint32_t nb = uint32_t(found);
                    const uint32_t cls = lm.brick_class[nb];
                    const uint8_t* first = lm.q + size_t(lm.node_first[nb]) * L;
                    const uint64_t nmask = lm.node_mask[nb];
                    // Class A (the first node's bytes) and class B (the rest).
                    for (int part = 0; part < 2 && open; ++part) {
                        if (part == 1 && (cls >> 31)) break;  // no class B
                        const bool uniform = part == 0 || ((cls >> 30) & 1u);
                        const uint8_t* cq =
                            part == 0 ? first : first + size_t((cls >> 24) & 63u) * L;
                        // Keys the class could strike: most share a uniform class's bytes.
                        uint32_t strikers = open;
                        if (uniform)
                            for (uint32_t w = open; w; w &= w - 1)
                                if (same_bytes(cq, keys[__builtin_ctz(w)].q, L))
                                    strikers &= ~(1u << __builtin_ctz(w));
                        if (!strikers) continue;
                        const uint32_t box = part == 0 ? (cls & 0xfffu) : ((cls >> 12) & 0xfffu);
                        auto at = [box](int t) { return int32_t((box >> (2 * t)) & 3u); };
                        const Vec3<S> c0 = lm.node(4 * bi + at(0), 4 * bj + at(1), 4 * bk + at(2));
                        const Vec3<S> c1 = lm.node(4 * bi + at(3), 4 * bj + at(4), 4 * bk + at(5));
                        const uint64_t members =
                            part == 0 ? lm.class_a[nb] : nmask & ~lm.class_a[nb];
                        for (uint32_t w = strikers & open; w; w &= w - 1) {
                            const int k = __builtin_ctz(w);
                            Key& key = keys[k];
                            const Vec3<S> gap = vmax(vmax(key.lo - c1, c0 - key.hi), zero);
                            if (dot(gap, gap) > R2) continue;
                            S lo, hi;
                            key.side_of.range(c0, c1, &lo, &hi);
                            if (key.side > 0 ? hi <= -tol : lo >= tol) continue;
                            // The class's nodes within R of the key's box, not clearly on the
                            // other side: those with other bytes strike.
                            const Vec3<Real> klo(key.lo), khi(key.hi);
                            const Real r2(R2), t(-tol), sgn(S(key.side));
                            const uint64_t near_nodes = passing(
                                bi, bj, bk, members, [&](const Vec3<Real>& y) {
                                    const Real zr = num::constant<Real>(0.0);
                                    const Vec3<Real> yg =
                                        vmax(vmax(klo - y, y - khi), Vec3<Real>(zr, zr, zr));
                                    return (dot(yg, yg) <= r2) & (sgn * key.side_of(y) > t);
                                });
                            for (uint64_t bits = near_nodes; bits && key.live; bits &= bits - 1) {
                                const int s = __builtin_ctzll(bits);
                                if (!uniform) {
                                    const uint64_t below = nmask & ((uint64_t(1) << s) - 1);
                                    const uint8_t* qy =
                                        first + size_t(__builtin_popcountll(below)) * L;
                                    if (same_bytes(qy, key.q, L)) continue;
                                }
                                strike(k, slot_position(lm, bi, bj, bk, s));
                            }
                        }
                    }
                }
    uint64_t cert = 0;  // slots of certified nodes
    for (int k = 0; k < nkeys; ++k) cert |= keys[k].live;
    set_node_bits(lm, ub, cert);  // slot bits to node bits (node index order)
}

/// Whether used brick ub's certificates are there, computing them first when nobody has;
/// false while another thread computes them.
template <class Real, class S>
bool certificates_ready(const GridData<S>& g, const LightMeshData<S>& lm, uint32_t ub) {
    uint32_t* word = &lm.cert_state[ub >> 4];
    const int shift = 2 * int(ub & 15);
    uint32_t w = atomic::load_acquire(word);
    const uint32_t st = (w >> shift) & 3u;
    if (st == cert_done) return true;
    if (st == cert_busy) return false;
    // Claim the brick: set its state to busy unless another thread did first.
    do {
        if (((w >> shift) & 3u) != cert_empty) return false;
    } while (!atomic::compare_exchange_acquire(word, &w, w | (uint32_t(cert_busy) << shift)));
    // The bits of its nodes may be left from an earlier build.
    clear_node_bits(lm, ub);
    certify_brick<Real>(g, lm, ub);
    atomic::fetch_xor_release(word, uint32_t(cert_done ^ cert_busy) << shift);  // busy -> done
    return true;
}

/// Whether stored node idx is certified (its brick's certificates being ready): a point whose
/// front node it is takes its bytes, with no segment test.
template <class S>
inline bool node_certified(const LightMeshData<S>& lm, uint32_t idx) {
    return (atomic::load_relaxed(&lm.cert_bits[idx >> 5]) >> (idx & 31)) & 1u;
}

}  // namespace lmm::detail
