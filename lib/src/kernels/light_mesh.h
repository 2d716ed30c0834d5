// Light mesh kernels (SPEC section 3): node visibility for a range of bricks, and the
// interpolation set D(P) of a shaded point (algorithm Psi of the paper) with its mean node
// visibility per light. The node segment tests of one point form a packet (lanes = nodes).
//
// Exact shortcuts (RenderParams::lmm_shortcuts; a test holds them to the literal pictures):
// - Uniform candidates: when every candidate node (steps 1-2 passed) stores the same byte for
//   every light, the mean over D(P) does not depend on which nodes step 3 drops, so the first
//   visible node settles it; vbar is then q / 255, bit for bit the literal sum / (255 m).
// - Uniform probe: each brick records two classes of nodes (those with its first node's bytes
//   and the rest) with their bounding boxes. When every class that some node of D(P) could
//   come from holds one common value, one node in front of P settles D(P) without listing the
//   candidates; the lanes of a packet on one primitive share one such probe. When the class
//   boxes are too loose, the probe tests the nodes themselves (common_front_bytes): those
//   within r of the group's points box and in front of its plane (points on one plane), inside
//   the solid (points inside a sphere or box) or outside it (points on its outside), a
//   superset of every lane's candidates, with mixed class B nodes compared byte by byte.
// - Known bytes: a lane the probe could not settle because primitives are near still knows the
//   common bytes; its first visible candidate settles it. The probe tests the lanes' front
//   nodes (the likeliest candidates) in one packet against the group's near primitives first.
// - Lights that matter: a group's common bytes need agree only on the lights that some lane
//   needs (n.l > 0 with a margin, NearList::lights_needed); the shading never reads the
//   others' vbar. A sphere's points near one light's terminator see mixed bytes for that
//   light only (the sphere hides it from the nodes on its far side): fig1 with 4 lights,
//   20 % fewer points formed in full.
// - Group pass: the lanes a probe leaves (three or more) form D(P) together, in one walk over
//   the nodes within reach of their points box, the points as the packet (group_literal),
//   instead of each walking the bricks of its own candidate box.
// - Near primitives: a segment from P to a node lies within r of P, so only primitives whose
//   bounding box meets that ball can block it; they are gathered once per point and the node
//   packets are tested against them alone, with no grid walk. With none, every candidate is
//   visible and no segment is tested.
// - Own primitive: P's own primitive cannot hide a node in front of its tangent plane when it
//   is planar (flat shaded) or P is on the outside of a convex solid (sphere, box); from the
//   inside of a convex solid it blocks exactly the nodes outside the solid (OwnMode).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <utility>
#include "geom/light_mesh_data.h"
#include "kernels/grid_traverse.h"
#include "kernels/node_rays.h"
#include "lmm/config.h"
#include "lmm/light_mesh.h"

namespace lmm::detail {

/// Which of the coordinates 0..3 along each axis the slots of mask m use (bit v of occ[a]),
/// by folding the 64 slots (i + 4 j + 16 k) onto one row, column or layer.
inline void slot_occupancy(uint64_t m, uint32_t occ[3]) {
    uint64_t t = m | (m >> 32);
    t |= t >> 16;  // low 16 bits: (i, j) used by some k
    const uint64_t ij = t & 0xffff;
    t |= t >> 8;
    t |= t >> 4;
    occ[0] = uint32_t(t & 0xf);
    occ[1] = 0, occ[2] = 0;
    for (int v = 0; v < 4; ++v) {
        occ[1] |= uint32_t((ij >> (4 * v)) & 0xf ? 1 : 0) << v;
        occ[2] |= uint32_t((m >> (16 * v)) & 0xffff ? 1 : 0) << v;
    }
}

template <class S>
void brick_summary(LightMeshData<S>& m, uint32_t ub, int n);

template <class Real, class S = num::Scalar<Real>>
void light_mesh_compute_bricks(const SceneDesc& s, const GridData<S>& g, LightMeshData<S>& m,
                               uint32_t b0, uint32_t b1) {
    constexpr int L = num::lanes<Real>;
    alignas(64) S xs[64 + L], ys[64 + L], zs[64 + L];
    uint8_t qb[64 + L];  // one light's bytes of a brick's nodes
    const Real ids = lane_ids<Real>();
    const NodeRayCull<S> cull(g);
    uint32_t kept[direct_node_ray_prims];
    int32_t bc[3];
    if (b0 < b1) m.brick_xyz(b0, &bc[0], &bc[1], &bc[2]);
    for (uint32_t ub = b0; ub < b1; ++ub) {
        if (ub > b0) m.next_brick_xyz(bc);
        const uint64_t mask = m.node_mask[ub];
        // The brick's lattice coordinates along each axis, as lm.node forms them.
        S at[3][4];
        for (int a = 0; a < 3; ++a)
            for (int t = 0; t < 4; ++t) at[a][t] = m.origin[a] + m.h * S(4 * bc[a] + t);
        int n = 0;
        for (uint64_t bits = mask; bits; bits &= bits - 1, ++n) {
            const int nb = __builtin_ctzll(bits);
            xs[n] = at[0][nb & 3], ys[n] = at[1][(nb >> 2) & 3], zs[n] = at[2][nb >> 4];
        }
        for (int k = n; k < n + L; ++k) xs[k] = xs[0], ys[k] = ys[0], zs[k] = zs[0];
        uint8_t* const q0 = m.q + size_t(m.node_first[ub]) * m.lights;
        // The box of the stored nodes, not of the brick: where a solid seals part of a brick,
        // the nodes left lie on one side of its faces, and the cull drops those faces.
        uint32_t occ[3];
        slot_occupancy(mask, occ);
        int lo_t[3], hi_t[3];
        for (int a = 0; a < 3; ++a)
            lo_t[a] = __builtin_ctz(occ[a]), hi_t[a] = 31 - __builtin_clz(occ[a]);
        const Vec3<S> blo(at[0][lo_t[0]], at[1][lo_t[1]], at[2][lo_t[2]]);
        const Vec3<S> bhi(at[0][hi_t[0]], at[1][hi_t[1]], at[2][hi_t[2]]);
        for (uint32_t li = 0; li < m.lights; ++li) {
            const Float3& lp = s.lights[li].position;
            const Vec3<S> ls(S(lp.x), S(lp.y), S(lp.z));
            // The primitives that could meet this brick's rays to the light (node_rays.h), or
            // -1: through the grid.
            const int kept_n = cull.template keep<Real>(blo, bhi, ls, kept);
            for (int base = 0; base < n; base += L) {
                const Vec3<Real> x(num::load<Real>(xs + base), num::load<Real>(ys + base),
                                   num::load<Real>(zs + base));
                const num::Mask<Real> valid = ids < Real(S(n - base));
                const Vec3<Real> to = Vec3<Real>(ls) - x;
                const Real dist = length(to);
                const Vec3<Real> dir = to * (num::constant<Real>(1.0) / dist);
                const Real v = kept_n >= 0
                                   ? node_ray_transmittance(g, kept, kept_n, x, dir, dist, valid)
                                   : transmittance(g, x, dir, dist, valid);
                num::store_bytes(quantize_visibility(v), qb + base);
            }
            // Into the node payloads after the packets: a loop of fixed length per packet and
            // one of n per light (their exits mispredicted once per packet).
            if (m.lights == 1) {
                std::memcpy(q0, qb, size_t(n));
            } else {
                for (int c = 0; c < n; ++c) q0[size_t(c) * m.lights + li] = qb[c];
            }
        }
        brick_summary(m, ub, n);
        m.forget_certificates(ub);
    }
}

/// Fills the class summary of used brick ub (n stored nodes) from its bytes. It runs once per
/// brick of every build: one pass over the stored nodes finds class A, and the class boxes
/// come from the class masks by bit folding.
template <class S>
void brick_summary(LightMeshData<S>& m, uint32_t ub, int n) {
    const size_t L = m.lights;
    const uint8_t* q = m.q + size_t(m.node_first[ub]) * L;
    auto same = [&](int a, int b) {
        return same_bytes(q + size_t(a) * L, q + size_t(b) * L, uint32_t(L));
    };
    int first_b = -1;
    bool b_uniform = true;
    uint64_t class_a = 0;
    const uint64_t mask = m.node_mask[ub];
    uint64_t rest = mask;
    for (int c = 0; c < n && rest; ++c, rest &= rest - 1) {
        if (same(c, 0)) class_a |= rest & (~rest + 1);  // the lowest remaining slot
        else if (first_b < 0) first_b = c;
        else b_uniform = b_uniform && same(c, first_b);
    }
    const uint64_t cls_mask[2] = {class_a, mask & ~class_a};
    uint32_t word = 0;
    for (int cls = 0; cls < 2; ++cls) {
        if (!cls_mask[cls]) continue;  // an empty class keeps a zero box
        uint32_t occ[3];
        slot_occupancy(cls_mask[cls], occ);
        for (int a = 0; a < 3; ++a) {
            const uint32_t lo = uint32_t(__builtin_ctz(occ[a]));
            const uint32_t hi = uint32_t(31 - __builtin_clz(occ[a]));
            word |= lo << (12 * cls + 2 * a);
            word |= hi << (12 * cls + 6 + 2 * a);
        }
    }
    word |= uint32_t(first_b < 0 ? 0 : first_b) << 24;
    word |= uint32_t(b_uniform ? 1 : 0) << 30;
    word |= uint32_t(first_b < 0 ? 1 : 0) << 31;
    m.brick_class[ub] = word;
    m.class_a[ub] = class_a;
}

/// Which lanes' points P (shading normal n) some node of the packed box (node indices within
/// brick (bi, bj, bk)) could pass steps 1-2 for: the box meets the ball B(P, r) and reaches
/// in front of P's tangent plane.
template <class Real, class S>
num::Mask<Real> box_reachable(const LightMeshData<S>& lm, const Vec3<Real>& P,
                              const Vec3<Real>& n, int32_t bi, int32_t bj, int32_t bk,
                              uint32_t box, const Prim<S>* inside_of) {
    auto at = [box](int k) { return int32_t((box >> (2 * k)) & 3u); };
    const Vec3<Real> b0(lm.node(4 * bi + at(0), 4 * bj + at(1), 4 * bk + at(2)));
    const Vec3<Real> b1(lm.node(4 * bi + at(3), 4 * bj + at(4), 4 * bk + at(5)));
    const Real zero = num::constant<Real>(0.0);
    const Vec3<Real> far(num::select(n.x > zero, b1.x, b0.x), num::select(n.y > zero, b1.y, b0.y),
                         num::select(n.z > zero, b1.z, b0.z));
    const Vec3<Real> gap = vmax(vmax(b0 - P, P - b1), Vec3<Real>(zero, zero, zero));
    const num::Mask<Real> reach = (dot(far - P, n) > Real(lm.eps)) & (dot(gap, gap) <= Real(lm.r2));
    if (!inside_of) return reach;
    // Only nodes inside the solid count (OwnMode): a box wholly outside it is unreachable.
    const Vec3<S> s0(lm.node(4 * bi + at(0), 4 * bj + at(1), 4 * bk + at(2)));
    const Vec3<S> s1(lm.node(4 * bi + at(3), 4 * bj + at(4), 4 * bk + at(5)));
    if (inside_of->kind == prim_sphere) {
        const Vec3<S> c = inside_of->a;
        const Vec3<S> e = vmax(vmax(s0 - c, c - s1), Vec3<S>(S(0), S(0), S(0)));
        return dot(e, e) < inside_of->b.y ? reach : num::Mask<Real>(false);
    }
    const bool overlap = s0.x < inside_of->b.x && s1.x > inside_of->a.x &&
                         s0.y < inside_of->b.y && s1.y > inside_of->a.y &&
                         s0.z < inside_of->b.z && s1.z > inside_of->a.z;
    return overlap ? reach : num::Mask<Real>(false);
}

/// Lattice index box of the nodes within r of the points box [plo, phi], clamped to the
/// lattice. Bounds within 2^-12 of a lattice plane take that plane, so that rounding never
/// drops a node at exactly r; the exact distance test decides.
/// The bounds along axis a, as numbers (integers), of one box or of a packet of boxes: one
/// text, so that both round alike.
template <class Real, class S>
inline void candidate_bounds(const LightMeshData<S>& lm, int a, const Real& plo, const Real& phi,
                             Real* lo, Real* hi) {
    const Real slack(S(1.0 / 4096)), inv_h(lm.inv_h), o(lm.origin[a]), r(lm.r);
    *lo = num::max(num::ceil((plo - o - r) * inv_h - slack), Real(S(0)));
    *hi = num::min(num::floor((phi - o + r) * inv_h + slack), Real(S(lm.dims[a] - 1)));
}

/// Whether every node outside a point's candidate box is also rejected by step 1, in floats:
/// then a test of step 1 needs no box test. A node outside the box on some axis lies more than
/// r + h / 4096 (the box's slack) from the point along that axis, less the rounding of the
/// box bounds, of the node's position and of the point's offset from the origin (each a few
/// ulp of the coordinates' magnitude M, about 4.5 M 2^-23 together) and of the squared
/// distance (a few ulp of r). So h / 4096 > 4.5 M 2^-23 + r 2^-21 suffices; the test asks for
/// four times that (h > 0.0088 M + 0.008 r, rounded up to 0.01 each). fig1 at h = 0.15 has it
/// (M about 7), at h = 0.05 not; scenes far from the origin do not.
template <class S>
inline bool candidate_box_implied(const LightMeshData<S>& lm) {
    return lm.box_implied;  // lattice_step_implies_boxes, stored by init
}

/// Lanes whose candidate box (candidate_bounds around their point P) holds the node of lattice
/// indices (i, j, k), as numbers; works on one point or a packet.
template <class Real, class S>
inline num::Mask<Real> in_candidate_box(const LightMeshData<S>& lm, const Vec3<Real>& P,
                                        const Real& i, const Real& j, const Real& k) {
    num::Mask<Real> ok(true);
    for (int a = 0; a < 3; ++a) {
        const Real pa = a == 0 ? P.x : (a == 1 ? P.y : P.z);
        const Real ia = a == 0 ? i : (a == 1 ? j : k);
        Real lo_a, hi_a;
        candidate_bounds(lm, a, pa, pa, &lo_a, &hi_a);
        ok = ok & (ia >= lo_a) & (ia <= hi_a);
    }
    return ok;
}

template <class S>
void candidate_box(const LightMeshData<S>& lm, const Vec3<S>& plo, const Vec3<S>& phi,
                   int32_t lo[3], int32_t hi[3]) {
    for (int a = 0; a < 3; ++a) {
        S l, h;
        candidate_bounds(lm, a, plo[a], phi[a], &l, &h);
        lo[a] = int32_t(l), hi[a] = int32_t(h);
    }
}

/// Calls f with the light count as a compile-time constant for 1 to 4 lights (0 for any
/// other count, to be read at run time), so that per-light byte loops unroll and keep their
/// sums in registers: the run-time loop took a quarter of lmm_visibility with 4 lights.
template <class F>
[[gnu::always_inline]] inline decltype(auto) with_light_count(uint32_t lights, F&& f) {
    switch (lights) {
        case 1: return f(std::integral_constant<uint32_t, 1>());
        case 2: return f(std::integral_constant<uint32_t, 2>());
        case 3: return f(std::integral_constant<uint32_t, 3>());
        case 4: return f(std::integral_constant<uint32_t, 4>());
        default: return f(std::integral_constant<uint32_t, 0>());
    }
}

/// Calls f(0), ..., f(NL - 1) with constant indices. GCC does not unroll such a loop at -O2
/// and then keeps per-light sums in memory; with 4 lights that cost the group pass 1.2 % of
/// the render's instructions.
template <class F, size_t... I>
LMM_FORCE_INLINE void for_each_fixed_light_(F& f, std::index_sequence<I...>) {
    (f(uint32_t(I)), ...);
}
template <uint32_t NL, class F>
LMM_FORCE_INLINE void for_each_fixed_light(F&& f) {
    for_each_fixed_light_(f, std::make_index_sequence<NL>());
}

/// Per-light sums of node bytes for nl lights, NL of them fixed at compile time (0: nl read at
/// run time); the fixed form adds with constant indices, so that the sums live in registers.
template <uint32_t NL>
struct ByteSums {
    uint32_t nl;
    uint32_t s[NL ? NL : max_lights] = {};
    LMM_FORCE_INLINE void add(const uint8_t* q) {
        if constexpr (NL == 0) {
            for (uint32_t li = 0; li < nl; ++li) s[li] += q[li];
        } else {
            for_each_fixed_light<NL>(
                [&](uint32_t li) __attribute__((always_inline)) { s[li] += q[li]; });
        }
    }
    void add_to(uint32_t* sum) const {
        for (uint32_t li = 0; li < nl; ++li) sum[li] += s[li];
    }
};

/// One set of bytes that every node seen so far shares: take() a node's bytes, false once
/// they differ.
struct CommonBytes {
    uint32_t lights;
    uint32_t mask = ~0u;  // the lights compared (bit li), see NearList::lights_needed
    const uint8_t* ref = nullptr;
    bool take(const uint8_t* q) {
        if (!ref) ref = q;
        return holds(q);
    }
    /// Whether some bytes were taken and q equals them: taking q again changes nothing.
    bool holds(const uint8_t* q) const { return ref && same_bytes_on(q, ref, lights, mask); }
};

/// Whether used brick ub is one class (all its stored nodes have its first node's bytes) and
/// those bytes are already common: then which of its nodes pass steps 1-2 does not matter to
/// a CommonBytes walk, and the brick needs no geometry.
template <class S>
inline bool brick_adds_nothing(const LightMeshData<S>& lm, uint32_t ub, const CommonBytes& c) {
    return (lm.brick_class[ub] >> 31) && c.holds(lm.q + size_t(lm.node_first[ub]) * lm.lights);
}

/// Calls f(bi, bj, bk, ub) for each used brick ub = (bi, bj, bk) that the lattice index box
/// [lo, hi] touches, until f returns false; returns whether it went through them all.
template <class S, class F>
[[gnu::always_inline]] inline bool for_each_brick_in(const LightMeshData<S>& lm,
                                                     const int32_t lo[3], const int32_t hi[3],
                                                     F&& f) {
    for (int32_t bk = lo[2] >> 2; bk <= hi[2] >> 2; ++bk)
        for (int32_t bj = lo[1] >> 2; bj <= hi[1] >> 2; ++bj)
            for (int32_t bi = lo[0] >> 2; bi <= hi[0] >> 2; ++bi) {
                const int64_t found = lm.find_brick(bi, bj, bk);
                if (found >= 0 && !f(bi, bj, bk, uint32_t(found))) return false;
            }
    return true;
}

/// The bytes every node that some lane's point could use (steps 1-2) shares, or null when
/// they differ. Bricks hold two classes of bytes (brick_summary); a class counts when its box
/// is reachable from some lane.
template <class Real, class S>
const uint8_t* common_reachable_bytes(const LightMeshData<S>& lm, const Vec3<Real>& P,
                                      const Vec3<Real>& n, const num::Mask<Real>& lanes,
                                      const int32_t lo[3], const int32_t hi[3],
                                      const Prim<S>* inside_of, uint32_t lights_mask) {
    CommonBytes common{lm.lights, lights_mask};
    const bool agree = for_each_brick_in(lm, lo, hi, [&](int32_t bi, int32_t bj, int32_t bk,
                                                          uint32_t ub)
                                                          __attribute__((always_inline)) {
        if (brick_adds_nothing(lm, ub, common)) return true;
        const uint32_t cls = lm.brick_class[ub];
        const uint8_t* first = lm.q + size_t(lm.node_first[ub]) * lm.lights;
        const bool a =
            num::any(lanes & box_reachable(lm, P, n, bi, bj, bk, cls & 0xfffu, inside_of));
        const bool b = !(cls >> 31) &&
                       num::any(lanes & box_reachable(lm, P, n, bi, bj, bk,
                                                      (cls >> 12) & 0xfffu, inside_of));
        if (a && b) return false;
        if (!a && !b) return true;
        if (b && !((cls >> 30) & 1u)) return false;
        return common.take(a ? first : first + size_t((cls >> 24) & 63u) * lm.lights);
    });
    return agree ? common.ref : nullptr;
}

/// Whether some stored node passes steps 1-2 for P (and lies inside `inside_of` when given,
/// see OwnMode); looks around the point half a radius in
/// front of P first, where nodes are likeliest to pass, and reports false when none there does
/// (the caller then forms D(P) in full, so a miss costs time, never correctness).
template <class S>
bool front_node_near(const LightMeshData<S>& lm, const Vec3<S>& P, const Vec3<S>& n,
                     const int32_t lo[3], const int32_t hi[3],
                     const Prim<S>* inside_of = nullptr) {
    const Vec3<S> c = P + n * (S(0.5) * lm.r) - lm.origin;
    const int32_t ci = int32_t(std::floor(c.x / lm.h + S(0.5)));
    const int32_t cj = int32_t(std::floor(c.y / lm.h + S(0.5)));
    const int32_t ck = int32_t(std::floor(c.z / lm.h + S(0.5)));
    auto passes = [&](int32_t i, int32_t j, int32_t k) {
        if (i < lo[0] || i > hi[0] || j < lo[1] || j > hi[1] || k < lo[2] || k > hi[2])
            return false;
        const Vec3<S> x = lm.node(i, j, k), dx = x - P;
        if (dot(dx, dx) > lm.r2 || dot(dx, n) <= lm.eps) return false;
        if (inside_of && !inside_solid(*inside_of, x)) return false;
        return lm.find(i, j, k) >= 0;
    };
    if (passes(ci, cj, ck)) return true;  // the likeliest: nearest to the probe point
    for (int32_t k = std::max(ck - 1, lo[2]); k <= std::min(ck + 1, hi[2]); ++k)
        for (int32_t j = std::max(cj - 1, lo[1]); j <= std::min(cj + 1, hi[1]); ++j)
            for (int32_t i = std::max(ci - 1, lo[0]); i <= std::min(ci + 1, hi[0]); ++i)
                if (passes(i, j, k)) return true;
    return false;
}

/// Candidate nodes of a point are at most (2 kI + 1)^3 (the lattice points of a cube of edge
/// 2r), plus a node each way of rounding slack (candidate_box); they span at most 4 bricks
/// per axis.
constexpr int max_candidates = 11 * 11 * 11;
constexpr int max_candidate_bricks = 4 * 4 * 4;

/// Brick-local node offsets (i, j, k) of node bit nb = (k * 4 + j) * 4 + i, as numbers, with a
/// packet's worth of padding so that any lane count loads whole packets.
template <class S>
struct BrickOffsets {
    S i[64 + 64], j[64 + 64], k[64 + 64];
};
template <class S>
constexpr BrickOffsets<S> make_brick_offsets() {
    BrickOffsets<S> o{};
    for (int nb = 0; nb < 64; ++nb) {
        o.i[nb] = S(nb & 3);
        o.j[nb] = S((nb >> 2) & 3);
        o.k[nb] = S(nb >> 4);
    }
    return o;
}
template <class S>
inline constexpr BrickOffsets<S> brick_offsets = make_brick_offsets<S>();

/// Node bits of a brick whose local coordinate on one axis (node bit = (k * 4 + j) * 4 + i)
/// lies in [lo, hi], for lo, hi in 0..3: tables, since every point asks for several bricks.
struct AxisMasks {
    uint64_t i[4][4], j[4][4], k[4][4];
};
constexpr AxisMasks make_axis_masks() {
    AxisMasks m{};
    for (int lo = 0; lo < 4; ++lo)
        for (int hi = lo; hi < 4; ++hi)
            for (int t = lo; t <= hi; ++t) {
                m.i[lo][hi] |= 0x1111111111111111ull << t;
                m.j[lo][hi] |= 0x000f000f000f000full << (4 * t);
                m.k[lo][hi] |= 0xffffull << (16 * t);
            }
    return m;
}
inline constexpr AxisMasks axis_masks = make_axis_masks();

/// Node bits of a brick whose local coordinates lie in [i0, i1] x [j0, j1] x [k0, k1]
/// (clamped to 0..3; the brick is known to meet the box).
inline uint64_t box_mask(int32_t i0, int32_t i1, int32_t j0, int32_t j1, int32_t k0,
                         int32_t k1) {
    auto c = [](int32_t v) { return v < 0 ? 0 : (v > 3 ? 3 : v); };
    return axis_masks.i[c(i0)][c(i1)] & axis_masks.j[c(j0)][c(j1)] &
           axis_masks.k[c(k0)][c(k1)];
}

/// Stored nodes of brick ub = (bi, bj, bk) inside the lattice index box [lo, hi].
template <class S>
inline uint64_t brick_candidates(const LightMeshData<S>& lm, uint32_t ub, int32_t bi,
                                 int32_t bj, int32_t bk, const int32_t lo[3],
                                 const int32_t hi[3]) {
    return lm.node_mask[ub] & box_mask(lo[0] - 4 * bi, hi[0] - 4 * bi, lo[1] - 4 * bj,
                                       hi[1] - 4 * bj, lo[2] - 4 * bk, hi[2] - 4 * bk);
}

/// Positions of the brick's nodes base .. base + lanes - 1 (node bit order), as a packet.
template <class Real, class S>
inline Vec3<Real> brick_node_packet(const LightMeshData<S>& lm, int32_t bi, int32_t bj,
                                    int32_t bk, int base) {
    const BrickOffsets<S>& off = brick_offsets<S>;
    const Real h(lm.h);
    return {Real(lm.origin.x) + h * (Real(S(4 * bi)) + num::load<Real>(off.i + base)),
            Real(lm.origin.y) + h * (Real(S(4 * bj)) + num::load<Real>(off.j + base)),
            Real(lm.origin.z) + h * (Real(S(4 * bk)) + num::load<Real>(off.k + base))};
}


/// Steps 1-2 over the candidate nodes m of brick (bi, bj, bk), a packet of nodes at a time:
/// `test(x)` gives the lanes of node positions x that pass, `on_pass(x, base, bits)` sees each
/// packet with passing nodes. Returns the passing node bits.
template <class Real, class S, class Test, class OnPass>
[[gnu::always_inline]] inline uint64_t brick_pass_bits(const LightMeshData<S>& lm, int32_t bi,
                                                       int32_t bj, int32_t bk, uint64_t m,
                                                       Test&& test, OnPass&& on_pass) {
    constexpr int L = num::lanes<Real>;
    constexpr uint32_t lane_bits = L >= 32 ? 0xffffffffu : ((1u << L) - 1u);
    uint64_t pass_bits = 0;
    for (int base = 0; base < 64; base += L) {
        const uint32_t want = uint32_t(m >> base) & lane_bits;
        if (!want) continue;
        const Vec3<Real> x = brick_node_packet<Real>(lm, bi, bj, bk, base);
        const uint32_t pass = want & num::bits(test(x));
        if (!pass) continue;
        pass_bits |= uint64_t(pass) << base;
        on_pass(x, base, pass);
    }
    return pass_bits;
}

/// How P's own primitive takes part in step 3 (the shortcuts only; the literal way tests it
/// like any other): it cannot block a node in front of P when it is planar and flat shaded or
/// P is on the outside of a convex solid; from the inside of a convex solid it blocks exactly
/// the nodes outside the solid (a chord stays inside); a smooth-shaded triangle is tested.
enum OwnMode : int { own_free = 0, own_blocks_outside = 1, own_tested = 2 };

/// Whether x lies inside the convex solid p (sphere or box).
template <class Real, class S>
num::Mask<Real> inside_solid(const Prim<S>& p, const Vec3<Real>& x) {
    if (p.kind == prim_sphere) {
        const Vec3<Real> d = x - Vec3<Real>(p.a);
        return dot(d, d) < Real(p.b.y);
    }
    return (x.x > Real(p.a.x)) & (x.x < Real(p.b.x)) & (x.y > Real(p.a.y)) &
           (x.y < Real(p.b.y)) & (x.z > Real(p.a.z)) & (x.z < Real(p.b.z));
}

/// At most this many near primitives are gathered; a point with more walks the grid instead.
constexpr int max_near = 32;

/// Segments from the offset origin reach at most r + spawn offset from P; the margin covers
/// rounding.
template <class S>
inline S near_radius(const GridData<S>& g, const LightMeshData<S>& lm) {
    return lm.r + S(3) * g.spawn_offset;
}

/// Indices of the primitives other than `own` (when own cannot block) whose bounding boxes
/// come within `radius` of the points box [plo, phi] (a point: plo = phi). Returns -1 when
/// there are more than max_near.
template <class S>
int near_primitives(const GridData<S>& g, const Vec3<S>& plo, const Vec3<S>& phi, S radius,
                    uint32_t own, bool include_own, uint32_t* out) {
    const S r2 = radius * radius;
    // Whether primitive id is near, by its box (and a sphere's centre: its box is loose).
    auto gap = [](S lo, S hi, S a, S b) { return std::max(std::max(lo - b, a - hi), S(0)); };
    auto near = [&](uint32_t id) __attribute__((always_inline)) {
        if (id == own && !include_own) return false;
        const Prim<S>& p = g.prims[id];
        const S ex = gap(p.lo.x, p.hi.x, plo.x, phi.x), ey = gap(p.lo.y, p.hi.y, plo.y, phi.y),
                ez = gap(p.lo.z, p.hi.z, plo.z, phi.z);
        if (ex * ex + ey * ey + ez * ez > r2) return false;
        if (p.kind != prim_sphere) return true;
        const S fx = gap(p.a.x, p.a.x, plo.x, phi.x), fy = gap(p.a.y, p.a.y, plo.y, phi.y),
                fz = gap(p.a.z, p.a.z, plo.z, phi.z);
        return std::sqrt(fx * fx + fy * fy + fz * fz) <= radius + p.b.x;
    };
    int n = 0;
    if (g.prim_count <= uint32_t(max_near)) {
        // A scene this small costs less to scan whole than cell by cell (with duplicates to
        // drop). The list may gain primitives whose boxes are near but that touch no cell in
        // reach; segments are tested against them, so visibility is the same.
        for (uint32_t id = 0; id < g.prim_count; ++id)
            if (near(id)) out[n++] = id;
        return n;
    }
    int32_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        lo[a] = int32_t(std::floor((plo[a] - radius - g.bmin[a]) * g.inv_cell[a]));
        hi[a] = int32_t(std::floor((phi[a] + radius - g.bmin[a]) * g.inv_cell[a]));
        lo[a] = lo[a] < 0 ? 0 : lo[a];
        hi[a] = hi[a] > g.res[a] - 1 ? g.res[a] - 1 : hi[a];
    }
    for (int32_t z = lo[2]; z <= hi[2]; ++z)
        for (int32_t y = lo[1]; y <= hi[1]; ++y)
            for (int32_t x = lo[0]; x <= hi[0]; ++x) {
                const uint32_t c = g.cell_index(x, y, z);
                for (uint32_t k = g.cell_start[c]; k < g.cell_start[c + 1]; ++k) {
                    const uint32_t id = g.items[k];
                    if (!near(id)) continue;
                    bool seen = false;
                    for (int i = 0; i < n && !seen; ++i) seen = out[i] == id;
                    if (seen) continue;
                    if (n == max_near) return -1;
                    out[n++] = id;
                }
            }
    return n;
}

}  // namespace lmm::detail

#include "kernels/node_certificates.h"

namespace lmm::detail {

/// Bounding box [*lo, *hi] of the points (px, py, pz) of the lanes in `lanes` (not empty).
template <class Real, class S>
inline void lanes_box(const S* px, const S* py, const S* pz, uint32_t lanes, Vec3<S>* lo,
                      Vec3<S>* hi) {
    // Reductions over the packet, not a loop over the lanes (a chain of min and max).
    const num::Mask<Real> m = num::mask_from_bits<Real>(lanes);
    const Real inf = num::infinity<Real>();
    const Real x = num::load<Real>(px), y = num::load<Real>(py), z = num::load<Real>(pz);
    *lo = Vec3<S>(num::reduce_min(num::select(m, x, inf)), num::reduce_min(num::select(m, y, inf)),
                  num::reduce_min(num::select(m, z, inf)));
    *hi = Vec3<S>(num::reduce_max(num::select(m, x, -inf)),
                  num::reduce_max(num::select(m, y, -inf)),
                  num::reduce_max(num::select(m, z, -inf)));
}

/// Whether the lanes in `lanes` (not empty) share one normal (nx, ny, nz); then *n is it and
/// *dmin the least P.n over their points (px, py, pz).
template <class Real, class S>
inline bool lanes_share_plane(const S* px, const S* py, const S* pz, const S* nx, const S* ny,
                              const S* nz, uint32_t lanes, Vec3<S>* n, S* dmin) {
    const int k0 = __builtin_ctz(lanes);
    *n = Vec3<S>(nx[k0], ny[k0], nz[k0]);
    const num::Mask<Real> same = (num::load<Real>(nx) == Real(n->x)) &
                                 (num::load<Real>(ny) == Real(n->y)) &
                                 (num::load<Real>(nz) == Real(n->z));
    if (lanes & ~num::bits(same)) return false;
    const Vec3<Real> p(num::load<Real>(px), num::load<Real>(py), num::load<Real>(pz));
    *dmin = num::reduce_min(num::select(num::mask_from_bits<Real>(lanes), dot(p, Vec3<Real>(*n)),
                                        num::infinity<Real>()));
    return true;
}

/// Primitives near a point or a group of points (near_primitives); count -1: too many, walk
/// the grid.
struct NearList {
    int count = -1;
    uint32_t ids[max_near];
    // With shortcuts: the bytes every node that some point of the group could use (steps
    // 1-2) shares, when the group probe found them; null when unknown or mixed.
    const uint8_t* common = nullptr;
    // The lights whose visibility some point of the group needs (bit li; n.l > 0 for some
    // lane, with a margin): common bytes need agree on those alone.
    uint32_t lights_needed = ~0u;
};

/// Lanes whose segment from o along unit dir, of length len, meets a primitive of the list.
template <class Real, class S>
num::Mask<Real> near_blocks(const GridData<S>& g, const NearList& near, const Vec3<Real>& o,
                            const Vec3<Real>& dir, const Real& len) {
    const Real zero = num::constant<Real>(0.0);
    num::Mask<Real> blocked(false);
    for (int i = 0; i < near.count; ++i) {
        const Roots<Real> rt = intersect(g.prims[near.ids[i]], g.poly2d, o, dir);
        blocked = blocked | (rt.m0 & (rt.t0 > zero) & (rt.t0 < len)) |
                  (rt.m1 & (rt.t1 > zero) & (rt.t1 < len));
    }
    return blocked;
}

/// Lanes whose segment o -> x some primitive of the list blocks (step 3 with primitives near,
/// the segment formed as lmm_visibility forms it).
template <class Real, class S>
num::Mask<Real> segments_blocked(const GridData<S>& g, const NearList& near,
                                 const Vec3<Real>& o, const Vec3<Real>& x) {
    const Vec3<Real> d = x - o;
    const Real len = length(d);
    const Vec3<Real> dir = d * (num::constant<Real>(1.0) / len);
    return near_blocks(g, near, o, dir, len);
}

/// Each lane's segment origin P + ng spawn_offset, formed in numbers as lmm_visibility forms
/// it (one point at a time), so that the rounding is the same.
template <class Real, class S>
Vec3<Real> segment_origins(const GridData<S>& g, const Vec3<Real>& P, const Vec3<Real>& ng) {
    constexpr int L = num::lanes<Real>;
    alignas(64) S px[L], py[L], pz[L], gx[L], gy[L], gz[L];
    num::store(P.x, px), num::store(P.y, py), num::store(P.z, pz);
    num::store(ng.x, gx), num::store(ng.y, gy), num::store(ng.z, gz);
    for (int k = 0; k < L; ++k) {
        const Vec3<S> o =
            Vec3<S>(px[k], py[k], pz[k]) + Vec3<S>(gx[k], gy[k], gz[k]) * g.spawn_offset;
        px[k] = o.x, py[k] = o.y, pz[k] = o.z;
    }
    return Vec3<Real>(num::load<Real>(px), num::load<Real>(py), num::load<Real>(pz));
}

struct LmmCounters {
    uint64_t points = 0, fallbacks = 0, nodes = 0, full_points = 0, node_tests = 0;
    uint64_t certified = 0;  // points settled by a certified node (node_certificates.h)
};

/// The front node of each lane: the node nearest P + n r / 2 (lattice indices to cx, cy, cz),
/// the likeliest in D(P), tested by steps 1-2, the lane's candidate box and `inside_of`.
/// Returns the lanes of `lanes` where it passes; whether it is stored is the caller's to look
/// up. The group probe asks it for a packet of points, lmm_visibility for one point.
template <class Real, class S>
uint32_t front_node_packet(const LightMeshData<S>& lm, const Vec3<Real>& P, const Vec3<Real>& n,
                           const num::Mask<Real>& lanes, const Prim<S>* inside_of, S* cx, S* cy,
                           S* cz) {
    const Vec3<Real> org(lm.origin);
    const Real h(lm.h), half(S(0.5)), inv_h(lm.inv_h);
    // Any node serves as the front node (the tests below decide whether it may be used), so
    // the nearest one by the reciprocal step is good enough.
    const Vec3<Real> c = P + n * Real(S(0.5) * lm.r) - org;
    const Vec3<Real> ci(num::floor(c.x * inv_h + half), num::floor(c.y * inv_h + half),
                        num::floor(c.z * inv_h + half));
    const Vec3<Real> x(org.x + h * ci.x, org.y + h * ci.y, org.z + h * ci.z);
    const Vec3<Real> dx = x - P;
    num::Mask<Real> ok = lanes & (dot(dx, dx) <= Real(lm.r2)) & (dot(dx, n) > Real(lm.eps));
    // Within the lane's candidate box. The front node lies within r / 2 + h / 2 of P on each
    // axis, and the box reaches r from P (rounded out to whole nodes), so from kI = 1.25 on
    // the node is inside by at least h / 8, far beyond the rounding of either (lattice
    // coordinates are below 2^16): the test could only pass.
    if (lm.r < S(1.25) * lm.h) ok = ok & in_candidate_box(lm, P, ci.x, ci.y, ci.z);
    if (inside_of) ok = ok & inside_solid(*inside_of, x);
    num::store(ci.x, cx), num::store(ci.y, cy), num::store(ci.z, cz);
    return num::bits(ok);
}

/// D(P) for point P with shading normal n (facing the ray) and geometric normal ng (same
/// side). Returns m, 0 for the fallback; fills vbar[light]. With shortcuts a uniform point
/// returns m = 1 after its first visible node.
template <class Real, class S = num::Scalar<Real>>
int lmm_visibility(const GridData<S>& g, const LightMeshData<S>& lm, const Vec3<S>& P,
                   const Vec3<S>& n, const Vec3<S>& ng, uint32_t own, int own_mode,
                   bool shortcuts, const NearList* given, S* vbar, LmmCounters& cnt) {
    constexpr int L = num::lanes<Real>;
    alignas(64) S xs[max_candidates + L], ys[max_candidates + L], zs[max_candidates + L];
    const uint8_t* qp[max_candidates];
    int32_t lo[3], hi[3];
    candidate_box(lm, P, P, lo, hi);
    // The front node: the node nearest P + n r / 2 (front_node_near's first try), the likeliest
    // in D(P). When it passes steps 1-2 and is certified (node_certificates.h: then it is
    // visible), it settles P. A point the group probe left (`given`) had its front node tried
    // there, with the same tests: it would fail again.
    if (!given && shortcuts && own_mode != own_tested && has_sides(g.prims[own])) {
        // The front node, by front_node_packet on numbers (a packet of one).
        S fx, fy, fz;
        const Prim<S>* inside_of = own_mode == own_blocks_outside ? &g.prims[own] : nullptr;
        const bool passes = front_node_packet<S, S>(lm, P, n, true, inside_of, &fx, &fy, &fz) != 0;
        uint32_t ub = 0;
        const int64_t f = passes ? lm.find(int32_t(fx), int32_t(fy), int32_t(fz), &ub) : -1;
        if (f >= 0 && certificates_ready<Real>(g, lm, ub) && node_certified(lm, uint32_t(f))) {
            ++cnt.points;
            ++cnt.certified;
            const uint8_t* bytes = lm.q + size_t(f) * lm.lights;
            for (uint32_t li = 0; li < lm.lights; ++li) vbar[li] = byte_visibility<S>(bytes[li]);
            return 1;
        }
    }
    NearList local;
    const NearList* nl = &local;
    if (shortcuts) {
        // Segments from the offset origin reach at most r + offset from P; the margin covers
        // rounding. A group's list (a superset: its points' union) serves each of its points.
        // (A per-point uniform probe as in lmm_group_probe costs more than the brick-wise
        // listing below saves; measured on fig1.)
        if (given) nl = given;
        else local.count = near_primitives(g, P, P, near_radius(g, lm), own,
                                           own_mode == own_tested, local.ids);
    }
    const int nn = nl->count;
    // Steps 1-2 brick by brick, on packets of a brick's nodes. The nodes that pass are kept as
    // bit masks per brick; only segment tests (step 3 with primitives near) need them listed.
    // Uniformity is tracked by class (brick_summary): class A nodes share their brick's first
    // bytes, class B nodes share bytes when the class word says so.
    const bool list_nodes = nn != 0;
    const bool inside_only = shortcuts && own_mode == own_blocks_outside;
    alignas(64) S px[L], py[L], pz[L];
    const Vec3<Real> Pv(P), nv(n);
    const Real r2(lm.r2), eps(lm.eps);
    uint32_t passed_brick[max_candidate_bricks];
    uint64_t passed_bits[max_candidate_bricks];
    int np = 0, nc = 0, count = 0;
    // Bytes known common to every candidate (the group probe): the first visible candidate
    // settles D(P), so segments are tested as soon as a packet of candidates is listed.
    const uint8_t* known = shortcuts && given ? given->common : nullptr;
    bool uniform = shortcuts && !known;
    CommonBytes common{lm.lights};
    const Vec3<S> o = P + ng * g.spawn_offset;
    const Vec3<Real> ov(o);
    const Real ids = lane_ids<Real>();
    // Step 3 for the listed candidates base.. (a packet; the list is padded): visible lanes.
    auto visible = [&](int base) {
        const Vec3<Real> x(num::load<Real>(xs + base), num::load<Real>(ys + base),
                           num::load<Real>(zs + base));
        const num::Mask<Real> valid = ids < Real(S(nc - base));
        const Vec3<Real> d = x - ov;
        const Real len = length(d);
        const Vec3<Real> dir = d * (num::constant<Real>(1.0) / len);
        const num::Mask<Real> blocked =
            nn < 0 ? occluded(g, ov, dir, len, valid) : near_blocks(g, *nl, ov, dir, len);
        cnt.node_tests += uint64_t(nc - base < L ? nc - base : L);
        return num::bits(valid & !blocked);
    };
    auto settle_known = [&]() {
        ++cnt.points;
        for (uint32_t li = 0; li < lm.lights; ++li) vbar[li] = byte_visibility<S>(known[li]);
        return 1;
    };
    int tested = 0;
    bool known_seen = false;  // a visible node with the known bytes
    for_each_brick_in(lm, lo, hi, [&](int32_t bi, int32_t bj, int32_t bk, uint32_t ub)
                                      __attribute__((always_inline)) {
        const uint64_t stored = lm.node_mask[ub];
        const uint64_t m = brick_candidates(lm, ub, bi, bj, bk, lo, hi);
        if (!m) return true;
        const uint64_t pass_bits = brick_pass_bits<Real>(
            lm, bi, bj, bk, m,
            [&](const Vec3<Real>& x) {
                const Vec3<Real> dx = x - Pv;
                num::Mask<Real> ok = (dot(dx, dx) <= r2) & (dot(dx, nv) > eps);
                // From inside its convex solid, P's own primitive blocks exactly the
                // nodes outside it (OwnMode): drop them here, before the uniform check.
                if (inside_only) ok = ok & inside_solid(g.prims[own], x);
                return ok;
            },
            [&](const Vec3<Real>& x, int base, uint32_t pass) {
                if (!list_nodes) return;
                num::store(x.x, px), num::store(x.y, py), num::store(x.z, pz);
                for (; pass; pass &= pass - 1) {
                    const int lane = __builtin_ctz(pass);
                    const uint64_t below = stored & ((uint64_t(1) << (base + lane)) - 1);
                    const size_t id = size_t(lm.node_first[ub]) +
                                      size_t(__builtin_popcountll(below));
                    xs[nc] = px[lane], ys[nc] = py[lane], zs[nc] = pz[lane];
                    qp[nc++] = lm.q + id * lm.lights;
                }
            });
        if (!pass_bits) return true;
        count += __builtin_popcountll(pass_bits);
        passed_brick[np] = ub, passed_bits[np++] = pass_bits;
        if (known) {  // the first visible node settles P
            known_seen = nn == 0;
            for (; !known_seen && nc - tested >= L; tested += L)
                known_seen = visible(tested) != 0;
            return !known_seen;
        }
        if (uniform) {
            const uint32_t cls = lm.brick_class[ub];
            const uint8_t* first = lm.q + size_t(lm.node_first[ub]) * lm.lights;
            if (pass_bits & lm.class_a[ub]) uniform = common.take(first);
            const uint64_t in_b = pass_bits & ~lm.class_a[ub];
            if (uniform && in_b && ((cls >> 30) & 1u))
                uniform = common.take(first + size_t((cls >> 24) & 63u) * lm.lights);
            else if (uniform && in_b)  // class B mixed: its nodes here may agree
                for (uint64_t bits = in_b; bits && uniform; bits &= bits - 1) {
                    const uint64_t below = stored & ((bits & (~bits + 1)) - 1);
                    uniform = common.take(
                        first + size_t(__builtin_popcountll(below)) * lm.lights);
                }
        }
        return true;
    });
    if (known_seen) return settle_known();
    ++cnt.points;
    if (count == 0) {
        ++cnt.fallbacks;
        return 0;
    }
    uint32_t sum[max_lights];
    for (uint32_t li = 0; li < lm.lights; ++li) sum[li] = 0;
    int m = 0;
    if (nn == 0) {
        // No primitive can block: D(P) is every candidate.
        if (uniform) {
            for (uint32_t li = 0; li < lm.lights; ++li)
                vbar[li] = byte_visibility<S>(common.ref[li]);
            return 1;
        }
        with_light_count(lm.lights, [&](auto fixed) {
            ByteSums<decltype(fixed)::value> acc{fixed() ? fixed() : lm.lights};
            for (int b = 0; b < np; ++b) {
                const uint64_t stored = lm.node_mask[passed_brick[b]];
                const uint8_t* q0 = lm.q + size_t(lm.node_first[passed_brick[b]]) * acc.nl;
                for (uint64_t bits = passed_bits[b]; bits; bits &= bits - 1) {
                    const uint64_t below = stored & ((bits & (~bits + 1)) - 1);
                    acc.add(q0 + size_t(__builtin_popcountll(below)) * acc.nl);
                }
            }
            acc.add_to(sum);
        });
        m = count;
    }
    if (nn != 0)  // pad the last node packet for the segment tests
        for (int k = nc; k < nc + L; ++k) xs[k] = xs[0], ys[k] = ys[0], zs[k] = zs[0];
    if (known) uniform = true, common.ref = known;
    for (int base = tested; base < nc && nn != 0; base += L) {
        uint32_t seen = visible(base);
        if (uniform) {
            if (!seen) continue;
            for (uint32_t li = 0; li < lm.lights; ++li)
                vbar[li] = byte_visibility<S>(common.ref[li]);
            return 1;
        }
        m += __builtin_popcount(seen);
        with_light_count(lm.lights, [&](auto fixed) {
            ByteSums<decltype(fixed)::value> acc{fixed() ? fixed() : lm.lights};
            for (; seen; seen &= seen - 1) acc.add(qp[base + __builtin_ctz(seen)]);
            acc.add_to(sum);
        });
    }
    if (m == 0) {
        ++cnt.fallbacks;
        return 0;
    }
    ++cnt.full_points;
    cnt.nodes += uint64_t(m);
    for (uint32_t li = 0; li < lm.lights; ++li) vbar[li] = S(sum[li]) / S(255 * m);
    return m;
}

/// The stored nodes some point of a group could use (steps 1-2 for any of them): within r of
/// the points box [plo, phi] and, when the points share the normal n (dmin: the least P.n),
/// in front of the nearest point's plane, both with a slack far above float rounding, so that
/// the set is a superset of every point's candidates.
template <class Real, class S>
struct GroupReach {
    S slack;
    Real reach2, front;
    Vec3<Real> lo, hi, n;
    bool planar;
    GroupReach(const LightMeshData<S>& lm, const Vec3<S>& plo, const Vec3<S>& phi,
               const Vec3<S>* plane_n, S dmin)
        : lo(plo), hi(phi), n(plane_n ? *plane_n : Vec3<S>(S(0), S(0), S(0))),
          planar(plane_n != nullptr) {
        S mag = lm.r;
        for (int a = 0; a < 3; ++a)
            mag = std::max(mag, std::max(std::fabs(plo[a]), std::fabs(phi[a])) + lm.r);
        slack = S(1.0 / 1024) * lm.r + S(1e-5) * mag;
        reach2 = Real((lm.r + slack) * (lm.r + slack));
        front = Real(dmin + lm.eps - slack);
    }
    num::Mask<Real> operator()(const Vec3<Real>& x) const {
        const Real zero = num::constant<Real>(0.0);
        const Vec3<Real> gap = vmax(vmax(lo - x, x - hi), Vec3<Real>(zero, zero, zero));
        num::Mask<Real> ok = dot(gap, gap) <= reach2;
        if (planar) ok = ok & (dot(x, n) > front);
        return ok;
    }
};

/// D(P) in full for the lanes `lanes` of a group (points within [plo, phi]; `plane_n` their
/// common normal and dmin the least P.n, when they share one), with the points as the packet.
/// The stored nodes within reach of the points box (and in front of the nearest point's plane)
/// are a superset of each lane's candidates; each is tested against every lane at once, as
/// lmm_visibility tests it against one lane: the same steps 1-2, the lane's candidate box,
/// `inside_of`, and step 3 against the group's near list (count >= 0), each lane's segment
/// formed as lmm_visibility forms it. The byte sums are integers below 2^24, exact in floats,
/// and vbar = sum / (255 m) as in lmm_visibility. Fills vbar of the lanes with m > 0 and
/// returns them; the others fall back to shadow rays.
template <class Real, class S>
uint32_t group_literal(const GridData<S>& g, const LightMeshData<S>& lm, const Vec3<S>& plo,
                       const Vec3<S>& phi, const Vec3<S>* plane_n, S dmin, const NearList& near,
                       const Vec3<Real>& P, const Vec3<Real>& n, const Vec3<Real>& ng,
                       uint32_t lanes, const Prim<S>* inside_of, S (*vbar)[num::lanes<Real>],
                       LmmCounters& cnt) {
    constexpr int L = num::lanes<Real>;
    const Real zero = num::constant<Real>(0.0), one = num::constant<Real>(1.0);
    // Each lane's candidate box; lanes outside `lanes` get an empty one.
    Real lo_i, lo_j, lo_k, hi_i, hi_j, hi_k;
    candidate_bounds(lm, 0, P.x, P.x, &lo_i, &hi_i);
    candidate_bounds(lm, 1, P.y, P.y, &lo_j, &hi_j);
    candidate_bounds(lm, 2, P.z, P.z, &lo_k, &hi_k);
    const num::Mask<Real> active = num::mask_from_bits<Real>(lanes);
    lo_i = num::select(active, lo_i, Real(S(1)));
    hi_i = num::select(active, hi_i, Real(S(0)));
    const bool box_implied = candidate_box_implied(lm);
    const Vec3<Real> ov = segment_origins(g, P, ng);
    const Real r2(lm.r2), eps(lm.eps);
    int32_t lo[3], hi[3];
    candidate_box(lm, plo, phi, lo, hi);
    const GroupReach<Real, S> reach(lm, plo, phi, plane_n, dmin);
    alignas(64) S nx[64], ny[64], nz[64];  // the brick's node positions, by slot
    alignas(64) S ms[L];
    uint32_t settled = 0;
    with_light_count(lm.lights, [&](auto fixed) {
        constexpr uint32_t NL = decltype(fixed)::value;
        const uint32_t nl = NL ? NL : lm.lights;
        Real acc[NL ? NL : max_lights];
        for (uint32_t li = 0; li < nl; ++li) acc[li] = zero;
        Real m = zero;
        // The lanes that see each node, and its bytes, kept until a chunk is full and then
        // summed in a loop of their own: in the node loop GCC kept the sums in memory, each
        // node waiting for the previous node's store (register pressure).
        constexpr int chunk = 64;
        uint32_t seen_bits[chunk];
        const uint8_t* seen_q[chunk];
        int n_seen = 0;
        auto add_seen = [&]() __attribute__((always_inline)) {
            for (int t = 0; t < n_seen; ++t) {
                const num::Mask<Real> sm = num::mask_from_bits<Real>(seen_bits[t]);
                const uint8_t* q = seen_q[t];
                // Masked adds (the unmasked lanes keep their sums, as adding 0 would).
                m = num::select(sm, m + one, m);
                auto add = [&](uint32_t li) __attribute__((always_inline)) {
                    acc[li] = num::select(sm, acc[li] + Real(byte_value<S>(q[li])), acc[li]);
                };
                if constexpr (NL == 0) {
                    for (uint32_t li = 0; li < nl; ++li) add(li);
                } else {
                    for_each_fixed_light<NL>(add);
                }
            }
            n_seen = 0;
        };
        // Node x (lattice indices i, j, k; bytes q) against every lane: the lanes that see it
        // go to the records above. Inlined, so that the lanes' points and boxes stay in
        // registers across nodes (as a call it kept them in memory).
        auto node = [&](const Vec3<Real>& x, int32_t i, int32_t j, int32_t k,
                        const uint8_t* q) __attribute__((always_inline)) {
            const Vec3<Real> dx = x - P;
            num::Mask<Real> ok = (dot(dx, dx) <= r2) & (dot(dx, n) > eps);
            if (box_implied) {
                ok = ok & active;
            } else {
                const Real gi = Real(S(i)), gj = Real(S(j)), gk = Real(S(k));
                ok = ok & (gi >= lo_i) & (gi <= hi_i) & (gj >= lo_j) & (gj <= hi_j) &
                     (gk >= lo_k) & (gk <= hi_k);
            }
            // A node that no lane sees adds zeros (exact) rather than leaving early: a third of
            // the nodes fail, unpredictably, and the branch cost more than the adds (frame
            // -3.7 % with 4 lights, -2 % with 1). Only the segment tests are worth skipping.
            num::Mask<Real> seen = ok;
            if (near.count != 0) {
                if (num::none(ok)) return;
                // Step 3, as lmm_visibility's packets test it, for the lanes' segments to x.
                cnt.node_tests += uint64_t(__builtin_popcount(num::bits(ok)));
                seen = ok & !segments_blocked(g, near, ov, x);
            }
            seen_bits[n_seen] = num::bits(seen);
            seen_q[n_seen++] = q;
            if (n_seen == chunk) add_seen();
        };
        for_each_brick_in(lm, lo, hi, [&](int32_t bi, int32_t bj, int32_t bk, uint32_t ub)
                                          __attribute__((always_inline)) {
            const uint64_t cand = brick_candidates(lm, ub, bi, bj, bk, lo, hi);
            if (!cand) return true;
            const uint64_t stored = lm.node_mask[ub];
            const uint8_t* q0 = lm.q + size_t(lm.node_first[ub]) * nl;
            const uint64_t pass = brick_pass_bits<Real>(
                lm, bi, bj, bk, cand,
                [&](const Vec3<Real>& x) {
                    // From inside its convex solid, P's own primitive blocks the nodes outside
                    // it (OwnMode).
                    return inside_of ? reach(x) & inside_solid(*inside_of, x) : reach(x);
                },
                [&](const Vec3<Real>& x, int base, uint32_t) __attribute__((always_inline)) {
                    num::store(x.x, nx + base), num::store(x.y, ny + base);
                    num::store(x.z, nz + base);
                });
            // One loop over the brick's passing nodes, not one per packet: each loop's exit
            // mispredicts.
            for (uint64_t b = pass; b; b &= b - 1) {
                const int nb = __builtin_ctzll(b);
                const uint64_t below = stored & ((uint64_t(1) << nb) - 1);
                node(Vec3<Real>(Real(nx[nb]), Real(ny[nb]), Real(nz[nb])), 4 * bi + (nb & 3),
                     4 * bj + ((nb >> 2) & 3), 4 * bk + (nb >> 4),
                     q0 + size_t(__builtin_popcountll(below)) * nl);
            }
            return true;
        });
        add_seen();
        num::store(m, ms);
        const num::Mask<Real> got = num::mask_from_bits<Real>(lanes) & (m > zero);
        settled = num::bits(got);
        const Real den = Real(S(255)) * num::select(got, m, one);
        for (uint32_t li = 0; li < nl; ++li)
            num::store(num::select(got, acc[li] / den, num::load<Real>(vbar[li])), vbar[li]);
    });
    uint64_t m_sum = 0;
    for (uint32_t b = settled; b; b &= b - 1) m_sum += uint64_t(ms[__builtin_ctz(b)]);
    const uint64_t points = uint64_t(__builtin_popcount(lanes));
    cnt.points += points;
    cnt.fallbacks += points - uint64_t(__builtin_popcount(settled));
    cnt.full_points += uint64_t(__builtin_popcount(settled));
    cnt.nodes += m_sum;
    return settled;
}

/// Node-exact form of common_reachable_bytes for a group of points on one plane (common
/// normal n, all points within [plo, phi], front plane offset dmin = min over the points of
/// P.n): the bytes every stored node within r of the points box and in front of the nearest
/// point's tangent plane shares, or null when they differ. Those nodes are a superset of every
/// point's candidates (steps 1-2): both tests carry a slack far above float rounding.
template <class Real, class S>
const uint8_t* common_front_bytes(const LightMeshData<S>& lm, const Vec3<S>& plo,
                                  const Vec3<S>& phi, const Vec3<S>* n, S dmin,
                                  const int32_t lo[3], const int32_t hi[3],
                                  const Prim<S>* inside_of, uint32_t lights_mask,
                                  const Prim<S>* outside_of = nullptr, S out_r = S(0)) {
    const GroupReach<Real, S> reach(lm, plo, phi, n, dmin);
    const S slack = reach.slack;
    // Points on the outside of a convex solid: a node in front of a tangent plane lies
    // outside the solid, so outside the solid shrunk by the slack (a sphere: to the points'
    // least distance out_r from its centre, less the slack).
    Prim<S> shrunk{};
    if (outside_of) {
        shrunk = *outside_of;
        if (shrunk.kind == prim_sphere) {
            const S rad = std::max(out_r - slack, S(0));
            shrunk.b.y = rad * rad;
        } else {
            shrunk.a = shrunk.a + Vec3<S>(slack, slack, slack);
            shrunk.b = shrunk.b - Vec3<S>(slack, slack, slack);
        }
    }
    CommonBytes common{lm.lights, lights_mask};
    const bool agree = for_each_brick_in(lm, lo, hi, [&](int32_t bi, int32_t bj, int32_t bk,
                                                          uint32_t ub)
                                                          __attribute__((always_inline)) {
        if (brick_adds_nothing(lm, ub, common)) return true;
        const uint64_t m = brick_candidates(lm, ub, bi, bj, bk, lo, hi);
        if (!m) return true;
        const uint64_t pass_bits = brick_pass_bits<Real>(
            lm, bi, bj, bk, m,
            [&](const Vec3<Real>& x) {
                num::Mask<Real> ok = reach(x);
                if (inside_of) ok = ok & inside_solid(*inside_of, x);
                if (outside_of) ok = ok & !inside_solid(shrunk, x);
                return ok;
            },
            [](const Vec3<Real>&, int, uint32_t) {});
        if (!pass_bits) return true;
        const uint32_t cls = lm.brick_class[ub];
        const uint8_t* first = lm.q + size_t(lm.node_first[ub]) * lm.lights;
        if ((pass_bits & lm.class_a[ub]) && !common.take(first)) return false;
        const uint64_t in_b = pass_bits & ~lm.class_a[ub];
        if (in_b && ((cls >> 30) & 1u))
            return common.take(first + size_t((cls >> 24) & 63u) * lm.lights);
        for (uint64_t bits = in_b; bits; bits &= bits - 1) {
            const uint64_t below = lm.node_mask[ub] & ((bits & (~bits + 1)) - 1);
            if (!common.take(first + size_t(__builtin_popcountll(below)) * lm.lights))
                return false;
        }
        return true;
    });
    return agree ? common.ref : nullptr;
}

/// vbar[light][lane] = q[light] / 255 for the lanes in `lanes`, a packet store per light.
template <class Real, class S>
inline void settle_lanes(const LightMeshData<S>& lm, const uint8_t* q, uint32_t lanes,
                         S (*vbar)[num::lanes<Real>]) {
    if (!lanes) return;
    const num::Mask<Real> on = num::mask_from_bits<Real>(lanes);
    for (uint32_t li = 0; li < lm.lights; ++li)
        num::store(num::select(on, Real(byte_visibility<S>(q[li])), num::load<Real>(vbar[li])),
                   vbar[li]);
}

/// Lanes of `lanes` whose segment from the offset origin P + ng spawn_offset (as
/// lmm_visibility forms it) to node (cx, cy, cz) no primitive of the near list blocks.
template <class Real, class S>
uint32_t front_segments_clear(const GridData<S>& g, const LightMeshData<S>& lm,
                              const NearList& near, const Vec3<Real>& P, const Vec3<Real>& ng,
                              const S* cx, const S* cy, const S* cz, uint32_t lanes) {
    constexpr int L = num::lanes<Real>;
    alignas(64) S xx[L], xy[L], xz[L];
    const int t = __builtin_ctz(lanes);
    for (int k = 0; k < L; ++k) {  // lanes outside `lanes`: any stored node
        const int at = ((lanes >> k) & 1) ? k : t;
        const Vec3<S> xn = lm.node(int32_t(cx[at]), int32_t(cy[at]), int32_t(cz[at]));
        xx[k] = xn.x, xy[k] = xn.y, xz[k] = xn.z;
    }
    const Vec3<Real> xv(num::load<Real>(xx), num::load<Real>(xy), num::load<Real>(xz));
    return lanes & num::bits(!segments_blocked(g, near, segment_origins(g, P, ng), xv));
}

/// The front nodes of a group's lanes (front_node_packet: lattice indices) and the lanes whose
/// front node passes steps 1-2 and is stored, as the group probe found them.
template <class S>
struct FrontNodes {
    const S *cx, *cy, *cz;
    uint32_t stored;
};

/// Packet form of the uniform probe for lanes whose points lie on one primitive, on one side
/// of it (so that `own_mode` is common): one near-primitive query and one class walk over
/// the union of their neighbourhoods, then a front node per lane. Fills vbar[light][lane] of
/// the lanes it settles and returns their bits; the others go to the group pass
/// (group_literal) or lmm_visibility, which take the group's near list from `near`.
template <class Real, class S = num::Scalar<Real>>
uint32_t lmm_group_walk(const GridData<S>& g, const LightMeshData<S>& lm, const Vec3<Real>& P,
                        const Vec3<Real>& n, const Vec3<Real>& ng, uint32_t group,
                        uint32_t own, int own_mode, S (*vbar)[num::lanes<Real>],
                        NearList& near, const FrontNodes<S>* front, LmmCounters& cnt) {
    constexpr int L = num::lanes<Real>;
    alignas(64) S px[L], py[L], pz[L], nx[L], ny[L], nz[L];
    num::store(P.x, px), num::store(P.y, py), num::store(P.z, pz);
    num::store(n.x, nx), num::store(n.y, ny), num::store(n.z, nz);
    Vec3<S> plo, phi;
    lanes_box<Real>(px, py, pz, group, &plo, &phi);
    near.count = near_primitives(g, plo, phi, near_radius(g, lm), own, own_mode == own_tested,
                                 near.ids);
    near.common = nullptr;
    if (near.count < 0) return 0;
    const Prim<S>* inside_of = own_mode == own_blocks_outside ? &g.prims[own] : nullptr;
    int32_t lo[3], hi[3];
    candidate_box(lm, plo, phi, lo, hi);
    const num::Mask<Real> lanes = num::mask_from_bits<Real>(group);
    // On a plane and on the outside of a convex solid the group's nodes themselves are tested
    // (the class boxes are loose there); elsewhere the brick classes.
    Vec3<S> n0;
    S dmin;
    const Prim<S>& op = g.prims[own];
    const uint8_t* ref = nullptr;
    if (inside_of) {
        // From inside a solid, the nodes inside it within reach of the group.
        ref = common_front_bytes<Real, S>(lm, plo, phi, nullptr, S(0), lo, hi, inside_of,
                                          near.lights_needed);
    } else if (lanes_share_plane<Real>(px, py, pz, nx, ny, nz, group, &n0, &dmin)) {
        ref = common_front_bytes<Real, S>(lm, plo, phi, &n0, dmin, lo, hi, nullptr,
                                          near.lights_needed);
    } else if (own_mode == own_free && (op.kind == prim_sphere || op.kind == prim_box)) {
        // Points on the outside of a convex solid (own_free: seen from outside).
        S out_r = std::numeric_limits<S>::max();
        for (uint32_t b = group; b; b &= b - 1) {
            const int k = __builtin_ctz(b);
            out_r = std::min(out_r, length(Vec3<S>(px[k], py[k], pz[k]) - op.a));
        }
        ref = common_front_bytes<Real, S>(lm, plo, phi, nullptr, S(0), lo, hi, nullptr,
                                          near.lights_needed, &op, out_r);
    } else {
        ref = common_reachable_bytes(lm, P, n, lanes, lo, hi, inside_of, near.lights_needed);
    }
    if (!ref) return 0;
    near.common = ref;  // lanes left to lmm_visibility know their bytes
    // The lanes' front nodes, and those that pass steps 1-2 and are stored: the probe's, or
    // found here.
    alignas(64) S fx[L], fy[L], fz[L];
    const S *cx = fx, *cy = fy, *cz = fz;
    uint32_t stored = 0;
    if (front) {
        cx = front->cx, cy = front->cy, cz = front->cz;
        stored = front->stored & group;
    } else {
        const uint32_t first_ok = front_node_packet(lm, P, n, lanes, inside_of, fx, fy, fz);
        for (uint32_t b = first_ok; b; b &= b - 1) {
            const int k = __builtin_ctz(b);
            if (lm.find(int32_t(fx[k]), int32_t(fy[k]), int32_t(fz[k])) >= 0) stored |= 1u << k;
        }
    }
    uint32_t settled = 0;
    if (near.count > 0) {
        // Primitives are near: the lanes' front nodes are tested as lmm_visibility tests its
        // first candidate, all lanes in one packet; the lanes whose node is stored and clear
        // settle, the others list their candidates in lmm_visibility.
        const uint32_t tested = stored;
        if (!tested) return 0;
        const uint32_t clear = front_segments_clear(g, lm, near, P, ng, cx, cy, cz, tested);
        cnt.node_tests += uint64_t(__builtin_popcount(tested));
        settle_lanes<Real>(lm, ref, clear, vbar);
        cnt.points += uint64_t(__builtin_popcount(clear));
        return clear;
    }
    for (uint32_t b = group; b; b &= b - 1) {
        const int k = __builtin_ctz(b);
        if (!((stored >> k) & 1)) {
            const Vec3<S> p(px[k], py[k], pz[k]);
            int32_t klo[3], khi[3];
            candidate_box(lm, p, p, klo, khi);
            if (!front_node_near(lm, p, Vec3<S>(nx[k], ny[k], nz[k]), klo, khi, inside_of))
                continue;
        }
        settled |= 1u << k;
    }
    settle_lanes<Real>(lm, ref, settled, vbar);
    cnt.points += uint64_t(__builtin_popcount(settled));
    return settled;
}

/// The LMM shortcuts for lanes whose points lie on one primitive, on one side of it (so that
/// `own_mode` is common). Lanes whose D(P) holds a certified node (node_certificates.h: then
/// it is visible) settle with its bytes: first the group's node, then each lane's front node
/// and the other lanes' ones; the others go through lmm_group_walk. Fills
/// vbar[light][lane] of the lanes it settles and returns their bits; the others go to the
/// group pass (group_literal) or lmm_visibility, which take the group's near list from
/// `near` (the walk's).
template <class Real, class S = num::Scalar<Real>>
uint32_t lmm_group_probe(const GridData<S>& g, const LightMeshData<S>& lm, const Vec3<Real>& P,
                         const Vec3<Real>& n, const Vec3<Real>& ng, uint32_t group,
                         uint32_t own, int own_mode, S (*vbar)[num::lanes<Real>],
                         NearList& near, LmmCounters& cnt) {
    constexpr int L = num::lanes<Real>;
    if (own_mode == own_tested || !has_sides(g.prims[own]))
        return lmm_group_walk(g, lm, P, n, ng, group, own, own_mode, vbar, near,
                              static_cast<const FrontNodes<S>*>(nullptr), cnt);
    const Prim<S>* inside_of = own_mode == own_blocks_outside ? &g.prims[own] : nullptr;
    // A certified node settles every point whose D(P) holds it (node_certificates.h), not
    // only the point whose front node it is. The lanes of `left` that node (i, j, k) passes
    // steps 1-2 for (and the candidate box, inside_of), all at once, settle with its bytes q.
    auto settle_by = [&](int32_t i, int32_t j, int32_t k, const uint8_t* q, uint32_t left)
                         __attribute__((always_inline)) {
        const Vec3<Real> x(lm.node(i, j, k));
        const Vec3<Real> dx = x - P;
        num::Mask<Real> ok = num::mask_from_bits<Real>(left) & (dot(dx, dx) <= Real(lm.r2)) &
                             (dot(dx, n) > Real(lm.eps));
        if (!candidate_box_implied(lm))
            ok = ok & in_candidate_box(lm, P, Real(S(i)), Real(S(j)), Real(S(k)));
        if (inside_of) ok = ok & inside_solid(*inside_of, x);
        const uint32_t more = num::bits(ok);
        settle_lanes<Real>(lm, q, more, vbar);
        return more;
    };
    uint32_t certified = 0;
    // First the group's node: the node nearest the middle of its first and last lanes' points
    // P + n r / 2 (a tile's opposite corners), which mostly serves the whole group.
    {
        const int ka = __builtin_ctz(group), kb = 31 - __builtin_clz(group);
        const S half_r = S(0.5) * lm.r;
        // The two lanes from one store of each packet (not a lane extraction each).
        alignas(64) S pv[6][L];
        num::store(P.x, pv[0]), num::store(P.y, pv[1]), num::store(P.z, pv[2]);
        num::store(n.x, pv[3]), num::store(n.y, pv[4]), num::store(n.z, pv[5]);
        const Vec3<S> pa(pv[0][ka], pv[1][ka], pv[2][ka]), pb(pv[0][kb], pv[1][kb], pv[2][kb]);
        const Vec3<S> na(pv[3][ka], pv[4][ka], pv[5][ka]), nb(pv[3][kb], pv[4][kb], pv[5][kb]);
        const Vec3<S> mid = (pa + na * half_r + pb + nb * half_r) * S(0.5) - lm.origin;
        const int32_t i = int32_t(std::floor(mid.x * lm.inv_h + S(0.5))),
                      j = int32_t(std::floor(mid.y * lm.inv_h + S(0.5))),
                      k = int32_t(std::floor(mid.z * lm.inv_h + S(0.5)));
        uint32_t ub = 0;
        const int64_t f = i >= 0 && j >= 0 && k >= 0 && i < lm.dims[0] && j < lm.dims[1] &&
                                  k < lm.dims[2]
                              ? lm.find(i, j, k, &ub)
                              : -1;
        if (f >= 0 && certificates_ready<Real>(g, lm, ub) && node_certified(lm, uint32_t(f)))
            certified = settle_by(i, j, k, lm.q + size_t(f) * lm.lights, group);
        if (certified == group) {
            cnt.points += uint64_t(__builtin_popcount(certified));
            cnt.certified += uint64_t(__builtin_popcount(certified));
            return certified;
        }
    }
    const num::Mask<Real> lanes = num::mask_from_bits<Real>(group & ~certified);
    alignas(64) S cx[L], cy[L], cz[L];
    const uint32_t first_ok = front_node_packet(lm, P, n, lanes, inside_of, cx, cy, cz);
    FrontNodes<S> front{cx, cy, cz, 0};  // for the walk
    const uint8_t* left_q = nullptr;  // bytes of a stored front node that is not certified
    bool mixed = false;               // two such differ
    constexpr int max_known = 8;      // certified front nodes: their bytes and a lane of each
    const uint8_t* known_q[max_known];
    int known_lane[max_known], n_known = 0;
    // The lanes' front nodes mostly share a brick or two: the lanes of one brick are found by
    // one packet compare and the brick is looked up once for them.
    const Real quarter(S(0.25));
    const Vec3<Real> ci(num::load<Real>(cx), num::load<Real>(cy), num::load<Real>(cz));
    const Vec3<Real> bc(num::floor(ci.x * quarter), num::floor(ci.y * quarter),
                        num::floor(ci.z * quarter));
    alignas(64) S slots[L];
    const Real slot_v = (ci.x - bc.x * Real(S(4))) + (ci.y - bc.y * Real(S(4))) * Real(S(4)) +
                        (ci.z - bc.z * Real(S(4))) * Real(S(16));
    num::store(slot_v, slots);
    for (uint32_t todo = first_ok; todo;) {
        const int k0 = __builtin_ctz(todo);
        const int32_t bi = int32_t(cx[k0]) >> 2, bj = int32_t(cy[k0]) >> 2,
                      bk = int32_t(cz[k0]) >> 2;
        const uint32_t same = todo & num::bits((bc.x == Real(S(bi))) & (bc.y == Real(S(bj))) &
                                               (bc.z == Real(S(bk))));
        todo &= ~same;
        const int64_t ub = lm.find_brick(bi, bj, bk);
        if (ub < 0) continue;
        const bool ready = certificates_ready<Real>(g, lm, uint32_t(ub));
        const uint64_t mask = lm.node_mask[ub];
        const uint32_t first = lm.node_first[ub];
        // Neighbouring lanes often share their front node: each node once, for its lanes.
        for (uint32_t left = same; left;) {
            const int k = __builtin_ctz(left);
            const uint32_t lanes_of_node = left & num::bits(slot_v == Real(slots[k]));
            left &= ~lanes_of_node;
            const uint32_t slot = uint32_t(slots[k]);
            if (!((mask >> slot) & 1)) continue;
            front.stored |= lanes_of_node;
            const uint32_t idx =
                first + uint32_t(__builtin_popcountll(mask & ((uint64_t(1) << slot) - 1)));
            const uint8_t* q = lm.q + size_t(idx) * lm.lights;
            if (!ready || !node_certified(lm, idx)) {
                // A candidate of the lanes left: two that differ rule out a common set (unless
                // the neighbours' nodes below settle their lanes; skipping the walk then costs
                // time only, the group pass being exact).
                if (!left_q) left_q = q;
                else mixed = mixed || !same_bytes_on(left_q, q, lm.lights, near.lights_needed);
                continue;
            }
            settle_lanes<Real>(lm, q, lanes_of_node, vbar);
            certified |= lanes_of_node;
            if (n_known < max_known) known_q[n_known] = q, known_lane[n_known++] = k;
        }
    }
    // The lanes left try the other lanes' certified front nodes.
    for (int c = 0; c < n_known && (group & ~certified); ++c) {
        const int k = known_lane[c];
        certified |= settle_by(int32_t(cx[k]), int32_t(cy[k]), int32_t(cz[k]), known_q[c],
                               group & ~certified);
    }
    cnt.points += uint64_t(__builtin_popcount(certified));
    cnt.certified += uint64_t(__builtin_popcount(certified));
    const uint32_t rest = group & ~certified;
    if (!rest) return certified;
    if (mixed) {
        // The walk would most likely find no common bytes: only the near list it makes is
        // needed.
        alignas(64) S px[L], py[L], pz[L];
        num::store(P.x, px), num::store(P.y, py), num::store(P.z, pz);
        Vec3<S> plo, phi;
        lanes_box<Real>(px, py, pz, rest, &plo, &phi);
        near.count = near_primitives(g, plo, phi, near_radius(g, lm), own, false, near.ids);
        near.common = nullptr;
        return certified;
    }
    return certified | lmm_group_walk(g, lm, P, n, ng, rest, own, own_mode, vbar, near, &front, cnt);
}

}  // namespace lmm::detail
