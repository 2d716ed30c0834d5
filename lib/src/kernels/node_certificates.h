// Node certificates: an exact shortcut of D(P) that replaces the group probe's brick walk.
//
// A node x of brick b is certified for primitive p when every stored node y within 2r of x
// that is not clearly on the other side of p's surface (the other side of a plane, the other
// of inside and outside a sphere or box) stores x's bytes. Let P be a point on p (p flat
// shaded or a convex solid) and x a node of D(P) in a brick certified for p. Every candidate
// y of P lies within r of P, so within 2r of x, and on P's side of p: in front of P's tangent
// plane, which for a plane is p's own side and for a convex solid is its outside; from inside
// a solid, D(P) holds inside nodes only (p blocks the rest). So all of D(P) stores x's bytes
// and vbar = q(x) / 255, bit for bit the literal mean. One visible node then settles P, with
// no walk over the bricks around it.
//
// Certificates are filled lazily, brick by brick, by the render threads that first need them
// (for the primitive of the point asking), in two arrays of the light mesh block: a state word
// per brick (atomic: empty, busy, done, with the primitive) and a bit per node. They depend on
// the bytes of the bricks around b, so light_mesh_compute empties the states of its bricks'
// neighbourhoods; a thread that finds a brick busy simply does without.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include "geom/light_mesh_data.h"
#include "geom/grid_data.h"

namespace lmm::detail {

enum : uint32_t { cert_empty = 0, cert_busy = 1, cert_done = 2 };

/// Whether p's surface has two sides a certificate can use: planar and flat shaded, or a
/// convex solid. A smooth-shaded triangle's tangent planes are not its plane.
template <class S>
inline bool has_sides(const Prim<S>& p) {
    return !(p.kind == prim_triangle && p.first != no_normals);
}

/// Plane of a planar primitive: unit normal and offset (n.x = d on the plane).
template <class S>
inline void prim_plane(const Prim<S>& p, Vec3<S>* n, S* d) {
    if (p.kind == prim_polygon) {
        *n = p.a, *d = p.b.x;
    } else {
        *n = normalize(cross(p.b, p.c));
        *d = dot(*n, p.a);
    }
}

/// Signed side of a point: distance from a plane, from a sphere's surface, or to a box's
/// surface (negative inside).
template <class S>
struct SurfaceSide {
    const Prim<S>& p;
    Vec3<S> n;
    S d = S(0);
    explicit SurfaceSide(const Prim<S>& prim) : p(prim), n(S(0), S(0), S(0)) {
        if (p.kind == prim_polygon || p.kind == prim_triangle) prim_plane(p, &n, &d);
    }
    S operator()(const Vec3<S>& y) const {
        switch (p.kind) {
            case prim_sphere:
                return length(y - p.a) - p.b.x;
            case prim_box: {
                const Vec3<S> in = vmin(y - p.a, p.b - y);
                const S inset = std::min(in.x, std::min(in.y, in.z));
                if (inset > S(0)) return -inset;
                const Vec3<S> out = vmax(vmax(p.a - y, y - p.b), Vec3<S>(S(0), S(0), S(0)));
                return length(out);
            }
            default:
                return dot(y, n) - d;
        }
    }
};

/// Whether the bytes of two nodes are equal (a handful of lights: no library call).
inline bool same_bytes(const uint8_t* a, const uint8_t* b, uint32_t lights) {
    for (uint32_t li = 0; li < lights; ++li)
        if (a[li] != b[li]) return false;
    return true;
}

/// Bounds [lo, hi] of surface_side over the box [b0, b1] (loose where it is cheap to be).
template <class S>
inline void side_range(const Prim<S>& p, const Vec3<S>& b0, const Vec3<S>& b1, S* lo, S* hi) {
    const S inf = std::numeric_limits<S>::infinity();
    const Vec3<S> zero(S(0), S(0), S(0));
    switch (p.kind) {
        case prim_sphere: {
            const Vec3<S> nearv = vmax(vmax(b0 - p.a, p.a - b1), zero);
            const Vec3<S> farv = vmax(b1 - p.a, p.a - b0);
            *lo = length(nearv) - p.b.x, *hi = length(farv) - p.b.x;
            return;
        }
        case prim_box: {
            *lo = -inf, *hi = inf;
            const Vec3<S> gap = vmax(vmax(p.a - b1, b0 - p.b), zero);
            if (gap.x > S(0) || gap.y > S(0) || gap.z > S(0)) {
                *lo = length(gap);  // wholly outside
                return;
            }
            const Vec3<S> in = vmin(b0 - p.a, p.b - b1);
            const S inset = std::min(in.x, std::min(in.y, in.z));
            if (inset > S(0)) *hi = -inset;  // wholly inside
            return;
        }
        default: {
            Vec3<S> n;
            S d;
            prim_plane(p, &n, &d);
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

/// Side tolerance: far above float rounding of points on a surface and of node positions,
/// far below eps (no stored node lies that close to a surface).
template <class S>
inline S certificate_tolerance(const LightMeshData<S>& lm) {
    S mag = lm.r;
    for (int a = 0; a < 3; ++a)
        mag = std::max(mag, std::max(std::fabs(lm.origin[a]),
                                     std::fabs(lm.origin[a] + lm.h * S(lm.dims[a]))));
    return S(1.0 / 1024) * lm.r + S(1e-5) * mag;
}

/// Bricks on each side of a brick whose nodes may lie within 2r (plus tolerance) of its
/// nodes: a node offset of at most R / h lattice steps from local coordinates 0..3.
template <class S>
inline int32_t certificate_reach(const LightMeshData<S>& lm) {
    const S R = S(2) * lm.r + certificate_tolerance(lm);
    return (3 + int32_t(std::floor(R / lm.h))) / 4;
}

/// Empties the certificate state of used brick ub (its bytes changed). Certificates read the
/// bytes of the bricks around theirs, so a render needs every brick computed since init or
/// since the lights last changed (which light_mesh_compute asks of its callers anyway).
template <class S>
inline void certificates_forget(const LightMeshData<S>& lm, uint32_t ub) {
    __atomic_store_n(&lm.cert_state[ub], cert_empty, __ATOMIC_RELAXED);
}

/// Computes the certificates of used brick ub for primitive p (has_sides) and sets its bits.
/// The brick's nodes fall into keys (bytes, side). The nodes around that could break a key's
/// certificates (other bytes, not clearly on the other side, within 2r) strike the key's
/// nodes they reach; neighbour bricks come nearest first and class by class (brick_summary),
/// so that a key whose nodes are all struck stops looking early.
template <class S>
void certify_brick(const LightMeshData<S>& lm, uint32_t ub, const Prim<S>& p) {
    constexpr int max_keys = 4;
    const SurfaceSide<S> surface_side(p);
    const S tol = certificate_tolerance(lm);
    const S R = S(2) * lm.r + tol, R2 = R * R;
    const uint32_t L = lm.lights;
    int32_t bc[3];
    lm.brick_xyz(ub, &bc[0], &bc[1], &bc[2]);
    struct Key {
        const uint8_t* q;
        int side;
        uint64_t live;   // slots of the key's nodes not struck yet
        Vec3<S> lo, hi;  // box of those nodes
    };
    Key keys[max_keys];
    int nkeys = 0;
    alignas(64) S xs[64], ys[64], zs[64];  // node positions by slot
    const uint64_t mask = lm.node_mask[ub];
    const uint8_t* q0 = lm.q + size_t(lm.node_first[ub]) * L;
    int c = 0;
    for (uint64_t bits = mask; bits; bits &= bits - 1, ++c) {
        const int nb = __builtin_ctzll(bits);
        const Vec3<S> x =
            lm.node(4 * bc[0] + (nb & 3), 4 * bc[1] + ((nb >> 2) & 3), 4 * bc[2] + (nb >> 4));
        xs[nb] = x.x, ys[nb] = x.y, zs[nb] = x.z;
        const S sx = surface_side(x);
        if (!(std::fabs(sx) > tol)) continue;  // on the surface: no side, no certificate
        const int side = sx > S(0) ? 1 : -1;
        const uint8_t* qx = q0 + size_t(c) * L;
        int k = 0;
        while (k < nkeys && !(keys[k].side == side && same_bytes(keys[k].q, qx, L))) ++k;
        if (k == nkeys) {
            if (nkeys == max_keys) continue;
            keys[k].q = qx, keys[k].side = side, keys[k].live = 0;
            keys[k].lo = x, keys[k].hi = x;
            ++nkeys;
        }
        keys[k].live |= uint64_t(1) << nb;
        keys[k].lo = vmin(keys[k].lo, x), keys[k].hi = vmax(keys[k].hi, x);
    }
    uint32_t open = (1u << nkeys) - 1;  // keys with live nodes
    // Strikes the live nodes of key k within R of y.
    auto strike = [&](int k, const Vec3<S>& y) {
        Key& key = keys[k];
        for (uint64_t bits = key.live; bits; bits &= bits - 1) {
            const int s = __builtin_ctzll(bits);
            const S dx = xs[s] - y.x, dy = ys[s] - y.y, dz = zs[s] - y.z;
            if (dx * dx + dy * dy + dz * dz <= R2) key.live &= ~(uint64_t(1) << s);
        }
        if (!key.live) open &= ~(1u << k);
    };
    const int32_t reach = certificate_reach(lm);
    const Vec3<S> zero(S(0), S(0), S(0));
    // Neighbour bricks by rings of growing Chebyshev distance.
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
                    // Class A (the first node's bytes) and class B (the rest, uniform or not).
                    for (int part = 0; part < 2 && open; ++part) {
                        if (part == 1 && (cls >> 31)) break;  // no class B
                        const uint32_t box = part == 0 ? (cls & 0xfffu) : ((cls >> 12) & 0xfffu);
                        auto at = [box](int t) { return int32_t((box >> (2 * t)) & 3u); };
                        const Vec3<S> c0 = lm.node(4 * bi + at(0), 4 * bj + at(1), 4 * bk + at(2));
                        const Vec3<S> c1 = lm.node(4 * bi + at(3), 4 * bj + at(4), 4 * bk + at(5));
                        S lo = S(0), hi = S(0);
                        bool ranged = false;
                        const bool uniform = part == 0 || ((cls >> 30) & 1u);
                        const uint8_t* cq =
                            part == 0 ? first : first + size_t((cls >> 24) & 63u) * L;
                        uint32_t want = 0;  // open keys this class may strike
                        for (uint32_t w = open; w; w &= w - 1) {
                            const int k = __builtin_ctz(w);
                            const Vec3<S> gap =
                                vmax(vmax(keys[k].lo - c1, c0 - keys[k].hi), zero);
                            if (dot(gap, gap) > R2) continue;
                            if (uniform && same_bytes(cq, keys[k].q, L)) continue;
                            if (!ranged) side_range(p, c0, c1, &lo, &hi), ranged = true;
                            if (keys[k].side > 0 ? hi <= -tol : lo >= tol) continue;
                            want |= 1u << k;
                        }
                        if (!want) continue;
                        const uint64_t members =
                            part == 0 ? lm.class_a[nb] : nmask & ~lm.class_a[nb];
                        for (uint64_t bits = members; bits && (want & open); bits &= bits - 1) {
                            const int t = __builtin_ctzll(bits);
                            const Vec3<S> y = lm.node(4 * bi + (t & 3), 4 * bj + ((t >> 2) & 3),
                                                      4 * bk + (t >> 4));
                            const uint8_t* qy =
                                first +
                                size_t(__builtin_popcountll(nmask & ((uint64_t(1) << t) - 1))) * L;
                            bool side_known = false;
                            S sy = S(0);
                            for (uint32_t w = want & open; w; w &= w - 1) {
                                const int k = __builtin_ctz(w);
                                if (same_bytes(qy, keys[k].q, L)) continue;
                                const Vec3<S> gap = vmax(vmax(keys[k].lo - y, y - keys[k].hi), zero);
                                if (dot(gap, gap) > R2) continue;
                                if (!side_known) sy = surface_side(y), side_known = true;
                                if (S(keys[k].side) * sy <= -tol) continue;
                                strike(k, y);
                            }
                        }
                    }
                }
    uint64_t cert = 0;  // slots of certified nodes
    for (int k = 0; k < nkeys; ++k) cert |= keys[k].live;
    // Slot bits to node bits (node index order).
    uint32_t idx = lm.node_first[ub];
    for (uint64_t bits = mask; bits; bits &= bits - 1, ++idx) {
        const uint64_t slot = bits & (~bits + 1);
        const uint64_t bit = uint64_t(1) << (idx & 63);
        if (cert & slot) __atomic_fetch_or(&lm.cert_bits[idx >> 6], bit, __ATOMIC_RELAXED);
        else __atomic_fetch_and(&lm.cert_bits[idx >> 6], ~bit, __ATOMIC_RELAXED);
    }
}

/// Whether used brick ub holds certificates for primitive own, computing them first when
/// nobody has (false while another thread computes them, or for a primitive without sides).
template <class S>
bool certificates_for(const GridData<S>& g, const LightMeshData<S>& lm, uint32_t ub,
                      uint32_t own) {
    uint32_t st = __atomic_load_n(&lm.cert_state[ub], __ATOMIC_ACQUIRE);
    if (st == cert_empty) {
        if (own >= (1u << 30) || !has_sides(g.prims[own])) return false;
        if (!__atomic_compare_exchange_n(&lm.cert_state[ub], &st, (own << 2) | cert_busy, false,
                                         __ATOMIC_ACQUIRE, __ATOMIC_RELAXED))
            return false;
        certify_brick(lm, ub, g.prims[own]);
        st = (own << 2) | cert_done;
        __atomic_store_n(&lm.cert_state[ub], st, __ATOMIC_RELEASE);
    }
    return st == ((own << 2) | cert_done);
}

/// Whether stored node idx is certified (its brick's state is done, see certificates_for).
template <class S>
inline bool node_certified(const LightMeshData<S>& lm, uint32_t idx) {
    return (__atomic_load_n(&lm.cert_bits[idx >> 6], __ATOMIC_RELAXED) >> (idx & 63)) & 1u;
}

}  // namespace lmm::detail
