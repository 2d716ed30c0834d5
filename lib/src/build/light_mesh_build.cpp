// Light mesh node set (once per scene and h, or per frame when lights move). A brick's node
// mask comes from the primitives listed in the grid cells its nodes' r-neighbourhood
// overlaps: per primitive, vectorised estimates (plane or sphere distance) class the brick's
// 64 nodes at once, and distance_to_prim decides only the nodes whose estimate lies within a
// rounding margin of r or eps (or that need an outline distance), so the node set is the one
// the exact distances give. Only candidate bricks are walked: those that some primitive's
// grown box meets. The init keeps their node masks in the caller's block (8 bytes each), so
// that ranges of candidates can be classified on different threads; the size query makes the
// same walk a window of the lattice at a time, with no memory.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "diag.h"
#include "geom/distance.h"
#include "geom/light_mesh_data.h"
#include "geom/sealed_solids.h"
#include "lmm/light_mesh.h"

namespace lmm {
namespace detail {
namespace {

size_t align_up(size_t x) {
    return (x + memory_alignment - 1) / memory_alignment * memory_alignment;
}

template <class S>
struct Lattice {
    Vec3<S> origin;
    S h, r, eps;
    int32_t dims[3], bdims[3];
    uint64_t bricks_dense;
};

template <class S>
Status make_lattice(const GridData<S>& g, const LightMeshParams& lp, Lattice<S>* L,
                    Diagnostic* diag) {
    if (!(lp.h > 0) || !std::isfinite(lp.h))
        return fail(diag, Status::invalid_argument, "light mesh: h = %g must be > 0",
                    double(lp.h));
    if (!(lp.ki > 0 && lp.ki <= max_ki))
        return fail(diag, Status::invalid_argument, "light mesh: kI = %g not in (0, %g]",
                    double(lp.ki), double(max_ki));
    const S h = S(lp.h), r = S(double(lp.ki) * double(lp.h));
    const Vec3<S> size = g.bmax - g.bmin;
    L->h = h, L->r = r;
    L->eps = S(1e-5 * std::sqrt(double(dot(size, size))));
    L->origin = g.bmin - Vec3<S>(r, r, r);
    L->bricks_dense = 1;
    for (int k = 0; k < 3; ++k) {
        const double n = std::floor((double(size[k]) + 2.0 * double(r)) / double(h)) + 1.0;
        if (n > 65536)
            return fail(diag, Status::out_of_range,
                        "light mesh: h = %g gives %.0f nodes on axis %d (at most 65536)",
                        double(lp.h), n, k);
        L->dims[k] = int32_t(n);
        L->bdims[k] = (L->dims[k] + 3) / 4;
        L->bricks_dense *= uint64_t(L->bdims[k]);
    }
    if (L->bricks_dense > (uint64_t(1) << 32))
        return fail(diag, Status::out_of_range, "light mesh: %llu bricks exceed 32 bits",
                    static_cast<unsigned long long>(L->bricks_dense));
    return Status::ok;
}

/// Slots of a brick (node i + 4 j + 16 k, i, j, k in 0..3) by coordinate: on[a][v] has the
/// slots whose coordinate on axis a is v, below[a][n] those whose coordinate is below n.
struct BrickSlots {
    uint64_t on[3][4], below[3][5];
};

constexpr BrickSlots make_brick_slots() {
    BrickSlots t{};
    for (int nb = 0; nb < 64; ++nb) {
        const int at[3] = {nb & 3, (nb >> 2) & 3, nb >> 4};
        for (int a = 0; a < 3; ++a) {
            t.on[a][at[a]] |= uint64_t(1) << nb;
            for (int n = at[a] + 1; n <= 4; ++n) t.below[a][n] |= uint64_t(1) << nb;
        }
    }
    return t;
}

constexpr BrickSlots slots = make_brick_slots();

/// Coordinates of the 64 node slots of the brick with nodes n0..n1 (as the lattice computes
/// them: origin + h * index); returns the slots inside the lattice.
template <class S>
uint64_t brick_nodes(const Lattice<S>& L, const int32_t n0[3], const int32_t n1[3], S* xs, S* ys,
                     S* zs) {
    const S o[3] = {L.origin.x, L.origin.y, L.origin.z};
    S at[3][4];
    for (int a = 0; a < 3; ++a)
        for (int v = 0; v < 4; ++v) at[a][v] = o[a] + L.h * S(n0[a] + v);
    // Rows of 4 slots: i runs along a row, j and k are fixed in it.
    for (int row = 0; row < 16; ++row)
        for (int i = 0; i < 4; ++i) {
            xs[4 * row + i] = at[0][i];
            ys[4 * row + i] = at[1][row & 3];
            zs[4 * row + i] = at[2][row >> 2];
        }
    return slots.below[0][n1[0] - n0[0] + 1] & slots.below[1][n1[1] - n0[1] + 1] &
           slots.below[2][n1[2] - n0[2] + 1];
}

/// Squared gap between the boxes [alo, ahi] and [blo, bhi] (0 when they meet).
template <class S>
inline S box_gap2(const Vec3<S>& alo, const Vec3<S>& ahi, const Vec3<S>& blo,
                  const Vec3<S>& bhi) {
    const S ex = std::max(std::max(alo.x - bhi.x, blo.x - ahi.x), S(0));
    const S ey = std::max(std::max(alo.y - bhi.y, blo.y - ahi.y), S(0));
    const S ez = std::max(std::max(alo.z - bhi.z, blo.z - ahi.z), S(0));
    return ex * ex + ey * ey + ez * ez;
}

/// Whether no edge of polygon p (its 2D outline) meets the rectangle [u0, u1] x [v0, v1]
/// (segment clipping against the rectangle's slabs).
template <class S>
bool outline_misses_rect(const Prim<S>& p, const S* poly2d, S u0, S u1, S v0, S v1) {
    const S* q = poly2d + 2 * p.first;
    S pu = q[2 * (p.count - 1)], pv = q[2 * (p.count - 1) + 1];
    for (uint32_t k = 0; k < p.count; ++k) {
        const S cu = q[2 * k], cv = q[2 * k + 1];
        const S a[2] = {pu, pv}, d[2] = {cu - pu, cv - pv}, lo[2] = {u0, v0}, hi[2] = {u1, v1};
        S t0 = S(0), t1 = S(1);
        bool miss = false;
        for (int ax = 0; ax < 2 && !miss; ++ax) {
            if (d[ax] == S(0)) {
                miss = a[ax] < lo[ax] || a[ax] > hi[ax];
                continue;
            }
            const S ta = (lo[ax] - a[ax]) / d[ax], tb = (hi[ax] - a[ax]) / d[ax];
            t0 = std::max(t0, std::min(ta, tb));
            t1 = std::min(t1, std::max(ta, tb));
            miss = t0 > t1;
        }
        if (!miss) return false;
        pu = cu, pv = cv;
    }
    return true;
}

/// Distance bands of a node estimate: below eps_lo it is within eps, above eps_hi beyond it;
/// likewise r_lo, r_hi for r. Between lo and hi only the exact distance decides.
template <class S>
struct Bands {
    S eps_lo, eps_hi, r_lo, r_hi;
};

/// Per-slot masks of the estimates: beyond r (or eps), and surely in (eps, r] or within eps.
struct Classes {
    uint64_t beyond_r, beyond_eps, sure_near, sure_absorbed;
};

/// 64 bytes of 0 or 1 (slot order) as a mask: a multiply gathers the low bits of 8 bytes
/// into the top byte.
inline uint64_t pack_bytes(const uint8_t* b) {
    uint64_t m = 0;
    for (int w = 0; w < 8; ++w) {
        uint64_t x;
        std::memcpy(&x, b + 8 * w, 8);
        m |= ((x * 0x0102040810204080ull) >> 56) << (8 * w);
    }
    return m;
}

/// Classes of 64 distance estimates (the loops vectorise).
template <class S>
Classes classify(const S* est, const Bands<S>& b) {
    alignas(64) uint8_t br[64], be[64], sn[64], sa[64];
    for (int nb = 0; nb < 64; ++nb) {
        const S e = est[nb];
        // Bitwise & and | (not && and ||): no branches, so the loop vectorises.
        br[nb] = uint8_t(e > b.r_hi);
        be[nb] = uint8_t(e > b.eps_hi);
        sn[nb] = uint8_t((e > b.eps_hi) & (e < b.r_lo));
        sa[nb] = uint8_t(e < b.eps_lo);
    }
    return {pack_bytes(br), pack_bytes(be), pack_bytes(sn), pack_bytes(sa)};
}

/// The same for a sphere of radius R from squared centre distances q (|sqrt(q) - R| against
/// a band t is q against (R -+ t)^2, with no square root per node).
template <class S>
Classes classify_sphere(const S* q, S R, const Bands<S>& b) {
    // Squared bounds of the shell |rho - R| < t: (R - t)^2 < q < (R + t)^2 (inner bound
    // only when R > t).
    auto inner2 = [R](S t) { return R > t ? (R - t) * (R - t) : S(-1); };
    auto outer2 = [R](S t) { return (R + t) * (R + t); };
    const S eps_lo_in = inner2(b.eps_lo), eps_lo_out = outer2(b.eps_lo);
    const S eps_hi_in = inner2(b.eps_hi), eps_hi_out = outer2(b.eps_hi);
    const S r_lo_in = inner2(b.r_lo), r_lo_out = outer2(b.r_lo);
    const S r_hi_in = inner2(b.r_hi), r_hi_out = outer2(b.r_hi);
    const bool any_absorbed = b.eps_lo > S(0);
    alignas(64) uint8_t br[64], be[64], sn[64], sa[64];
    for (int nb = 0; nb < 64; ++nb) {
        const S e = q[nb];
        br[nb] = uint8_t((e > r_hi_out) | (e < r_hi_in));
        be[nb] = uint8_t((e > eps_hi_out) | (e < eps_hi_in));
        sn[nb] = uint8_t(((e > eps_hi_out) | (e < eps_hi_in)) & (e < r_lo_out) & (e > r_lo_in));
        sa[nb] = uint8_t(any_absorbed & (e < eps_lo_out) & (e > eps_lo_in));
    }
    return {pack_bytes(br), pack_bytes(be), pack_bytes(sn), pack_bytes(sa)};
}

/// The slots (coordinates xs, ys, zs) that lie clearly inside a sealed solid: one of the
/// primitives solid[0 .. n) (opaque spheres and boxes the camera is outside) or a sealed mesh
/// whose box meets the brick's [blo, bhi]. Loops over all 64 slots, without branches, so that
/// they vectorise.
template <class S>
uint64_t sealed_slots(const GridData<S>& g, const SealedSolids<S>& ss, const uint32_t* solid,
                      int n, const Vec3<S>& blo, const Vec3<S>& bhi, const S* xs, const S* ys,
                      const S* zs) {
    const S m = ss.margin;
    alignas(64) uint8_t in[64];
    alignas(64) S worst[64];
    uint64_t inside = 0;
    for (int t = 0; t < n; ++t) {
        const Prim<S>& p = g.prims[solid[t]];
        if (p.kind == prim_sphere) {
            if (!(p.b.x > m)) continue;
            const S lim2 = (p.b.x - m) * (p.b.x - m);
            for (int nb = 0; nb < 64; ++nb) {
                const S dx = xs[nb] - p.a.x, dy = ys[nb] - p.a.y, dz = zs[nb] - p.a.z;
                in[nb] = uint8_t(dx * dx + dy * dy + dz * dz < lim2);
            }
        } else {
            for (int nb = 0; nb < 64; ++nb)
                in[nb] = uint8_t((xs[nb] > p.a.x + m) & (xs[nb] < p.b.x - m) &
                                 (ys[nb] > p.a.y + m) & (ys[nb] < p.b.y - m) &
                                 (zs[nb] > p.a.z + m) & (zs[nb] < p.b.z - m));
        }
        inside |= pack_bytes(in);
    }
    for (uint32_t k = 0; k < ss.solids; ++k) {
        if (box_gap2(ss.lo[k], ss.hi[k], blo, bhi) > S(0)) continue;
        // Inside: behind every face plane by more than the margin.
        for (int nb = 0; nb < 64; ++nb) worst[nb] = -std::numeric_limits<S>::infinity();
        for (uint32_t f = ss.first[k]; f < ss.first[k + 1]; ++f) {
            const Vec3<S> nf = ss.n[f];
            const S df = ss.d[f];
            for (int nb = 0; nb < 64; ++nb)
                worst[nb] = std::max(worst[nb], nf.x * xs[nb] + nf.y * ys[nb] + nf.z * zs[nb] - df);
        }
        for (int nb = 0; nb < 64; ++nb) in[nb] = uint8_t(worst[nb] < -m);
        inside |= pack_bytes(in);
    }
    return inside;
}

/// Mask of the stored nodes of brick (bi, bj, bk): minimum surface distance in (eps, r], and
/// neither inside a sealed solid nor near only dead sides of primitives (sealed_solids.h;
/// the nodes left out so are added to *sealed).
template <class S>
uint64_t brick_mask(const GridData<S>& g, const SceneDesc& s, const Lattice<S>& L,
                    const SealedSolids<S>& ss, int32_t bi, int32_t bj, int32_t bk,
                    uint64_t* sealed) {
    const int32_t b[3] = {bi, bj, bk};
    int32_t n0[3], n1[3], c0[3], c1[3];
    for (int k = 0; k < 3; ++k) {
        n0[k] = 4 * b[k];
        n1[k] = std::min(n0[k] + 3, L.dims[k] - 1);
        const S lo = L.origin[k] + L.h * S(n0[k]) - L.r, hi = L.origin[k] + L.h * S(n1[k]) + L.r;
        const S cs = g.cell[k], bm = g.bmin[k];
        c0[k] = int32_t(std::floor((lo - bm) / cs));
        c1[k] = int32_t(std::floor((hi - bm) / cs));
        if (c1[k] < 0 || c0[k] >= g.res[k]) return 0;
        c0[k] = std::max(c0[k], 0);
        c1[k] = std::min(c1[k], g.res[k] - 1);
    }
    // The brick's nodes span [blo, bhi]; a primitive farther than r from that box (or, when
    // planar, from its plane at every corner) cannot mark any of them.
    Vec3<S> blo = L.origin + Vec3<S>(L.h * S(n0[0]), L.h * S(n0[1]), L.h * S(n0[2]));
    Vec3<S> bhi = L.origin + Vec3<S>(L.h * S(n1[0]), L.h * S(n1[1]), L.h * S(n1[2]));
    // Pruning keeps a relative margin so that nodes at exactly r (lattice planes through
    // faces) are decided by the exact distance, as without pruning.
    const S reach_r = L.r * S(1.001);
    // A node farther than r from a planar primitive's plane is farther than r from it: its
    // distance cannot bring the node's minimum into (eps, r]. The margin covers the rounding
    // of both distances (relative to the coordinates' size).
    S mag = S(0);
    for (int a = 0; a < 3; ++a)
        mag = std::max(mag, std::max(std::fabs(g.bmin[a]), std::fabs(g.bmax[a])) + L.r);
    const S plane_r = reach_r + S(1e-5) * mag;
    // Only the class of a node's minimum counts: at most eps (absorbing), in (eps, r], above r.
    // A node in (eps, r] keeps its class under any distance above eps, so a planar primitive
    // whose plane is farther than eps (with the margin) cannot change it.
    const S tol = S(1e-5) * mag;
    const S plane_eps = L.eps + tol;
    // An estimate of a distance by another formula (or the same one vectorised) differs from
    // distance_to_prim's by far less than tol: it classes a node on its own unless it lies
    // within tol of r or eps.
    const Bands<S> bands{L.eps - tol, plane_eps, L.r - tol, plane_r};
    // The class as two masks over the brick's 64 node slots: some primitive within eps
    // (absorbing), some within r. Stored: near and not absorbed.
    uint64_t near = 0, absorbed = 0, valid = 0;
    uint64_t near_any = 0;  // near some primitive, by a dead side too (counted as sealed)
    alignas(64) S xs[64], ys[64], zs[64], est[64];
    bool have_nodes = false;
    // Primitives already taken (a primitive listed in several cells counts once): a bit per
    // primitive id below taken_bits, a short list for the others.
    constexpr uint32_t taken_bits = 1024;
    uint64_t taken[taken_bits / 64] = {};
    constexpr int max_seen = 64;
    uint32_t seen[max_seen];
    int n_seen = 0;
    constexpr int max_solid = 8;
    uint32_t solid[max_solid];
    int n_solid = 0;
    // Nodes whose class only the exact distance to primitive id decides (inside: those that
    // project inside a polygon; live: not on a dead side of it).
    auto exact_distances = [&](uint32_t id, uint64_t exact, uint64_t inside_mask, uint64_t live) {
        const Prim<S>& p = g.prims[id];
        for (; exact; exact &= exact - 1) {
            const int nb = __builtin_ctzll(exact);
            const uint64_t bit = uint64_t(1) << nb;
            const Vec3<S> node(xs[nb], ys[nb], zs[nb]);
            if (p.kind != prim_box && !(inside_mask & bit)) {
                // A surface lies in its bounding box, so the gap to the box bounds the
                // distance from below; it often settles the node before a costly exact
                // distance (outline, triangle, sphere).
                const S gap = std::sqrt(box_gap2(p.lo, p.hi, node, node));
                if (gap > plane_r || ((near & bit) && gap > plane_eps)) continue;
            }
            const S d = p.kind == prim_polygon
                            ? distance_to_polygon(s, p, node, (inside_mask & bit) != 0)
                            : distance_to_prim(g, s, p, node);
            if (d <= L.eps) absorbed |= bit;
            if (d <= L.r) near_any |= bit, near |= bit & live;
        }
    };
    struct Pending {
        uint32_t id;
        uint64_t exact, inside, live;
    };
    constexpr int max_pending = 32;
    Pending pending[max_pending];
    int n_pending = 0;
    for (int32_t z = c0[2]; z <= c1[2]; ++z)
        for (int32_t y = c0[1]; y <= c1[1]; ++y)
            for (int32_t x = c0[0]; x <= c1[0]; ++x) {
                const uint32_t c = g.cell_index(x, y, z);
                for (uint32_t it = g.cell_start[c]; it < g.cell_start[c + 1]; ++it) {
                    const uint32_t id = g.items[it];
                    if (id < taken_bits) {
                        uint64_t& word = taken[id / 64];
                        const uint64_t bit = uint64_t(1) << (id % 64);
                        if (word & bit) continue;
                        word |= bit;
                    } else {
                        bool again = false;
                        for (int k = 0; k < n_seen && !again; ++k) again = seen[k] == id;
                        if (again) continue;
                        if (n_seen < max_seen) seen[n_seen++] = id;
                    }
                    const Prim<S>& p = g.prims[id];
                    const S gap2 = box_gap2(p.lo, p.hi, blo, bhi);
                    if (gap2 > reach_r * reach_r) continue;
                    // Sealing spheres and boxes that may hold nodes of the brick seal those
                    // nodes (more than max_solid: fewer sealed).
                    if (ss.on && n_solid < max_solid && gap2 == S(0) && ss.seals_prim(id))
                        solid[n_solid++] = id;
                    const bool sphere = p.kind == prim_sphere;
                    if (sphere) {
                        // The shell R - r .. R + r around the centre must meet the box.
                        S near2 = S(0), far2 = S(0);
                        for (int a = 0; a < 3; ++a) {
                            const S lo_d = blo[a] - p.a[a], hi_d = bhi[a] - p.a[a];
                            const S e = std::max(std::max(lo_d, -hi_d), S(0));
                            near2 += e * e;
                            const S f = std::max(std::fabs(lo_d), std::fabs(hi_d));
                            far2 += f * f;
                        }
                        const S outer = p.b.x + reach_r, inner = p.b.x - reach_r;
                        if (near2 > outer * outer || (inner > S(0) && far2 < inner * inner))
                            continue;
                    }
                    const bool planar = p.kind == prim_polygon || p.kind == prim_triangle;
                    Vec3<S> nrm(S(0), S(0), S(0));
                    S off = S(0);
                    if (planar) {
                        plane_of(p, &nrm, &off);
                        const Vec3<S> mid = (blo + bhi) * S(0.5), half = (bhi - blo) * S(0.5);
                        const S reach = half.x * std::fabs(nrm.x) + half.y * std::fabs(nrm.y) +
                                        half.z * std::fabs(nrm.z);
                        if (std::fabs(dot(nrm, mid) - off) > reach + reach_r) continue;
                    }
                    if (!have_nodes) {
                        have_nodes = true;
                        valid = brick_nodes(L, n0, n1, xs, ys, zs);
                    }
                    const uint64_t todo = valid & ~absorbed;
                    uint64_t exact = todo, inside_mask = 0;
                    // Nodes on a dead side of p (sealed_solids.h) cannot use p: p absorbs
                    // them within eps but does not make them near.
                    uint64_t live = ~uint64_t(0);
                    if (const uint8_t dead = planar && ss.on ? ss.dead_sides(id) : 0) {
                        alignas(64) uint8_t pos[64], neg[64];
                        for (int nb = 0; nb < 64; ++nb) {
                            const S side = nrm.x * xs[nb] + nrm.y * ys[nb] + nrm.z * zs[nb] - off;
                            pos[nb] = uint8_t(side > S(0)), neg[nb] = uint8_t(side < S(0));
                        }
                        if (dead & 1) live &= ~pack_bytes(pos);
                        if (dead & 2) live &= ~pack_bytes(neg);
                    }
                    if (planar || sphere) {
                        // est: the plane distance (for a planar primitive a lower bound of the
                        // distance, and the distance where the node projects inside a
                        // polygon) or the sphere distance.
                        Classes cls;
                        if (planar) {
                            for (int nb = 0; nb < 64; ++nb)
                                est[nb] = std::fabs(nrm.x * xs[nb] + nrm.y * ys[nb] +
                                                    nrm.z * zs[nb] - off);
                            cls = classify(est, bands);
                        } else {
                            for (int nb = 0; nb < 64; ++nb) {
                                const S dx = xs[nb] - p.a.x, dy = ys[nb] - p.a.y,
                                        dz = zs[nb] - p.a.z;
                                est[nb] = dx * dx + dy * dy + dz * dz;
                            }
                            cls = classify_sphere(est, p.b.x, bands);
                        }
                        const uint64_t cand = todo & ~(cls.beyond_r | (near & cls.beyond_eps));
                        uint64_t settled = sphere ? cand : 0;  // est is the distance
                        const int ua = int(p.b.y), va = int(p.b.z);
                        if (p.kind == prim_polygon && cand &&
                            outline_misses_rect(p, g.poly2d, blo[ua] - tol, bhi[ua] + tol,
                                                blo[va] - tol, bhi[va] + tol)) {
                            // No edge comes within tol of the brick's (u, v) rectangle: its
                            // nodes all lie on one side of the outline, far enough for the
                            // inside test to be exact, so one test serves them all.
                            const int nb = __builtin_ctzll(cand);
                            const Vec3<S> node(xs[nb], ys[nb], zs[nb]);
                            inside_mask = projects_inside_polygon(g, p, node) ? cand : 0;
                            settled = inside_mask;
                        } else if (p.kind == prim_polygon) {
                            // The inside test depends on u, v only: one per column of the
                            // brick along the dropped axis.
                            for (int cu = 0; cu < 4; ++cu)
                                for (int cv = 0; cv < 4; ++cv) {
                                    const uint64_t col =
                                        slots.on[ua][cu] & slots.on[va][cv] & cand;
                                    if (!col) continue;
                                    const int nb = __builtin_ctzll(col);
                                    const Vec3<S> node(xs[nb], ys[nb], zs[nb]);
                                    if (projects_inside_polygon(g, p, node)) inside_mask |= col;
                                }
                            settled = inside_mask;
                        }
                        absorbed |= settled & cls.sure_absorbed;
                        near |= settled & cls.sure_near & live;
                        near_any |= settled & cls.sure_near;
                        exact = cand & ~(settled & (cls.sure_absorbed | cls.sure_near));
                    }
                    if (!exact) continue;
                    if (n_pending < max_pending) {
                        pending[n_pending++] = {id, exact, inside_mask, live};
                        continue;
                    }
                    exact_distances(id, exact, inside_mask, live);
                }
            }
    // The exact distances last, once every primitive's estimates have made their nodes near or
    // absorbed: a node already near needs another primitive's distance only if it might lie
    // within eps of it, and one absorbed needs none (the classes are ors over the primitives,
    // so the order does not change them).
    for (int k = 0; k < n_pending; ++k)
        exact_distances(pending[k].id, pending[k].exact & ~absorbed, pending[k].inside,
                        pending[k].live);
    uint64_t stored = near & ~absorbed;
    if (stored && ss.on) stored &= ~sealed_slots(g, ss, solid, n_solid, blo, bhi, xs, ys, zs);
    *sealed += uint64_t(__builtin_popcountll(near_any & ~absorbed & ~stored));
    return stored;
}

/// Sets in `cand` every brick of dense indices [d0, d1) (bit d - d0; zeroed, d0 a multiple of
/// 64) that some primitive's bounding box, grown by r and a margin, meets: only those can hold
/// stored nodes (a node within r of a primitive lies in its grown box). Most of a lattice's
/// bricks are empty, and brick_mask costs more to find that out than this costs per
/// primitive. Init marks the whole lattice at once; the size query, which has no memory,
/// marks it a window at a time, with the same arithmetic, so that both find the same bricks.
template <class S>
void mark_candidate_bricks(const GridData<S>& g, const Lattice<S>& L, uint64_t* cand,
                           uint64_t d0, uint64_t d1) {
    const S grow = L.r * S(1.01) + S(1e-4) * g.extent;
    const uint64_t row_len = uint64_t(L.bdims[0]);
    const uint64_t plane = row_len * uint64_t(L.bdims[1]);
    for (uint32_t id = 0; id < g.prim_count; ++id) {
        const Prim<S>& p = g.prims[id];
        int32_t b0[3], b1[3];
        bool empty = false;
        for (int a = 0; a < 3; ++a) {
            // Node indices of the grown box, one more on each side for rounding, clamped.
            const S top = S(L.dims[a] - 1);
            const S lo = std::min(std::max((p.lo[a] - grow - L.origin[a]) / L.h - S(1), S(0)), top);
            const S hi = std::min(std::max((p.hi[a] + grow - L.origin[a]) / L.h + S(1), S(0)), top);
            b0[a] = int32_t(std::floor(lo)) >> 2, b1[a] = int32_t(std::ceil(hi)) >> 2;
            empty = empty || b0[a] > b1[a];
        }
        if (empty) continue;
        // Only the layers of bricks that the window reaches.
        const int32_t k0 = std::max(b0[2], int32_t(d0 / plane));
        const int32_t k1 = std::min(b1[2], int32_t((d1 - 1) / plane));
        for (int32_t bk = k0; bk <= k1; ++bk)
            for (int32_t bj = b0[1]; bj <= b1[1]; ++bj) {
                const uint64_t row = (uint64_t(bk) * uint64_t(L.bdims[1]) + uint64_t(bj)) * row_len;
                const uint64_t first = std::max(row + uint64_t(b0[0]), d0);
                const uint64_t last = std::min(row + uint64_t(b1[0]) + 1, d1);  // one past
                for (uint64_t d = first; d < last;) {
                    // The run's bits within d's word at once.
                    const uint64_t end = std::min(last, (d | 63) + 1);
                    const uint64_t n = end - d;
                    cand[(d - d0) >> 6] |= (n == 64 ? ~uint64_t(0) : ((uint64_t(1) << n) - 1))
                                           << (d & 63);
                    d = end;
                }
            }
    }
}

/// The size query's walk, a window of the lattice at a time (no memory): calls
/// f(bi, bj, bk, mask) for each candidate brick (empty masks included), in storage order.
template <class S, class F>
void for_each_candidate(const GridData<S>& g, const SceneDesc& s, const Lattice<S>& L,
                        const SealedSolids<S>& ss, uint64_t* sealed, F&& f) {
    constexpr uint64_t window_words = 128;  // 1 KiB of stack: 8192 bricks a window
    uint64_t cand[window_words];
    for (uint64_t d0 = 0; d0 < L.bricks_dense; d0 += 64 * window_words) {
        const uint64_t d1 = std::min(L.bricks_dense, d0 + 64 * window_words);
        std::memset(cand, 0, sizeof cand);
        mark_candidate_bricks(g, L, cand, d0, d1);
        for (uint64_t w = 0; w < (d1 - d0 + 63) / 64; ++w)
            for (uint64_t b = cand[w]; b; b &= b - 1) {
                int32_t bi, bj, bk;
                dense_brick_xyz(d0 + w * 64 + uint64_t(__builtin_ctzll(b)), L.bdims, &bi, &bj,
                                &bk);
                f(bi, bj, bk, brick_mask(g, s, L, ss, bi, bj, bk, sealed));
            }
    }
}

struct Sizes {
    uint64_t bricks = 0, nodes = 0;
    size_t off_bits, off_rank, off_mask, off_first, off_coord, off_uniform, off_cert_state,
        off_cert_bits, off_q, total;
};

template <class S>
Sizes layout(const Lattice<S>& L, uint32_t lights, uint64_t bricks, uint64_t nodes) {
    Sizes z;
    z.bricks = bricks, z.nodes = nodes;
    const uint64_t words = (L.bricks_dense + 63) / 64;
    size_t at = align_up(sizeof(LightMeshData<S>));
    z.off_bits = at, at = align_up(at + 8 * words);
    z.off_rank = at, at = align_up(at + 4 * words);
    z.off_mask = at, at = align_up(at + 8 * bricks);
    z.off_first = at, at = align_up(at + 4 * bricks);
    z.off_coord = at, at = align_up(at + 8 * bricks);
    z.off_uniform = at, at = align_up(at + 4 * bricks);
    z.off_cert_state = at, at = align_up(at + 4 * ((size_t(bricks) + 15) / 16));
    z.off_cert_bits = at, at = align_up(at + 4 * ((size_t(nodes) + 31) / 32));
    z.off_q = at, at = align_up(at + size_t(nodes) * lights);
    z.total = at;
    return z;
}

/// The plan of an init (light_mesh_init_begin), at the start of the caller's block until
/// light_mesh_init_end puts the mesh header there. The candidate bricks' bitmap lies where the
/// mesh's brick bitmap will, their rank table where its rank table will, and their node masks
/// (8 bytes each, in candidate order) from `front`, the end of the arrays the lattice alone
/// sizes; light_mesh_init_bricks fills the masks, any ranges on any threads.
template <class S>
struct InitPlan {
    static constexpr uint32_t live = 0x494d4d4cu;  // "LMMI": begun, not yet ended
    uint32_t magic;
    Precision precision;
    uint32_t lights;
    uint32_t candidates;
    uint32_t classified;            // candidates whose masks are in, summed by the ranges
    uint32_t sealed_lo, sealed_hi;  // nodes left out as unreached: a 64-bit sum in two words
    size_t bytes, front;
    float h, ki;
    Lattice<S> L;
    SealedSolids<S> ss;
};

template <class S>
size_t required_bytes(const Lattice<S>& L, uint32_t lights, uint64_t bricks, uint64_t nodes,
                      uint64_t candidates) {
    return std::max(layout(L, lights, bricks, nodes).total,
                    layout(L, lights, 0, 0).total + 8 * size_t(candidates));
}

template <class S>
Status required(const SceneDesc& s, const Grid& grid, const LightMeshParams& lp, size_t* bytes,
                Diagnostic* diag) {
    const GridData<S>& g = grid_data<S>(grid.data);
    Lattice<S> L;
    if (Status st = make_lattice(g, lp, &L, diag); st != Status::ok) return st;
    const SealedSolids<S> ss = find_sealed_solids(s, g, lp, L.eps);
    uint64_t candidates = 0, bricks = 0, nodes = 0, sealed = 0;
    for_each_candidate(g, s, L, ss, &sealed, [&](int32_t, int32_t, int32_t, uint64_t m) {
        ++candidates;
        bricks += m != 0;
        nodes += uint64_t(__builtin_popcountll(m));
    });
    *bytes = required_bytes(L, s.light_count, bricks, nodes, candidates);
    return Status::ok;
}

template <class S>
Status init_begin(const SceneDesc& s, const Grid& grid, const LightMeshParams& lp, void* mem,
                  size_t bytes, uint32_t* candidates, Diagnostic* diag) {
    static_assert(sizeof(InitPlan<S>) <= sizeof(LightMeshData<S>), "the plan fits the header");
    const GridData<S>& g = grid_data<S>(grid.data);
    Lattice<S> L;
    if (Status st = make_lattice(g, lp, &L, diag); st != Status::ok) return st;
    if (mem && reinterpret_cast<uintptr_t>(mem) % memory_alignment)
        return fail(diag, Status::misaligned, "light mesh memory: not aligned to %u bytes",
                    unsigned(memory_alignment));
    // Too little memory: say how much the whole init needs (the size query's walk).
    auto short_of_memory = [&]() {
        size_t need = 0;
        if (Status st = required<S>(s, grid, lp, &need, diag); st != Status::ok) return st;
        return too_small(diag, "light mesh memory", need, bytes);
    };
    const Sizes z0 = layout(L, s.light_count, 0, 0);  // the arrays sized by the lattice alone
    if (!mem || bytes < z0.total) return short_of_memory();
    char* base = static_cast<char*>(mem);
    const uint64_t words = (L.bricks_dense + 63) / 64;
    auto* cand = reinterpret_cast<uint64_t*>(base + z0.off_bits);
    auto* rank = reinterpret_cast<uint32_t*>(base + z0.off_rank);
    std::memset(cand, 0, 8 * words);
    mark_candidate_bricks(g, L, cand, 0, L.bricks_dense);
    uint64_t count = 0;
    for (uint64_t w = 0; w < words; ++w) {
        rank[w] = uint32_t(count);
        count += uint64_t(__builtin_popcountll(cand[w]));
    }
    if (count > UINT32_MAX)
        return fail(diag, Status::out_of_range, "light mesh: %llu candidate bricks exceed 32 bits",
                    static_cast<unsigned long long>(count));
    if ((bytes - z0.total) / 8 < count) return short_of_memory();
    InitPlan<S> plan;
    std::memset(static_cast<void*>(&plan), 0, sizeof plan);
    plan.magic = InitPlan<S>::live;
    plan.precision = grid.precision;
    plan.lights = s.light_count;
    plan.candidates = uint32_t(count);
    plan.bytes = bytes, plan.front = z0.total;
    plan.h = lp.h, plan.ki = lp.ki;
    plan.L = L;
    const SealedSolids<S> ss = find_sealed_solids(s, g, lp, L.eps);
    std::memcpy(static_cast<void*>(&plan.ss), &ss, sizeof ss);  // with its zero padding
    std::memcpy(mem, &plan, sizeof plan);
    *candidates = uint32_t(count);
    return Status::ok;
}

/// The plan in `mem`, or null with the diagnostic set when there is none (or for the other
/// precision).
template <class S>
InitPlan<S>* live_plan(const SceneDesc& s, void* mem, Precision precision, const char* who,
                       Diagnostic* diag) {
    auto* plan = static_cast<InitPlan<S>*>(mem);
    if (!mem || reinterpret_cast<uintptr_t>(mem) % memory_alignment ||
        plan->magic != InitPlan<S>::live || plan->precision != precision) {
        fail(diag, Status::invalid_argument,
             "%s: the memory holds no light mesh init begun for this grid "
             "(light_mesh_init_begin)", who);
        return nullptr;
    }
    if (plan->lights != s.light_count) {
        fail(diag, Status::invalid_argument,
             "%s: the scene has %u lights, the init was begun with %u", who, s.light_count,
             plan->lights);
        return nullptr;
    }
    return plan;
}

template <class S>
Status init_bricks(const SceneDesc& s, const Grid& grid, void* mem, uint32_t c0, uint32_t c1,
                   Diagnostic* diag) {
    InitPlan<S>* plan = live_plan<S>(s, mem, grid.precision, "light_mesh_init_bricks", diag);
    if (!plan) return Status::invalid_argument;
    if (c0 > c1 || c1 > plan->candidates)
        return fail(diag, Status::out_of_range,
                    "light_mesh_init_bricks: range [%u, %u) not within the %u candidate bricks",
                    c0, c1, plan->candidates);
    if (c0 == c1) return Status::ok;
    const GridData<S>& g = grid_data<S>(grid.data);
    const Lattice<S>& L = plan->L;
    char* base = static_cast<char*>(mem);
    const Sizes z0 = layout(L, s.light_count, 0, 0);
    const uint64_t* cand = reinterpret_cast<const uint64_t*>(base + z0.off_bits);
    const uint32_t* rank = reinterpret_cast<const uint32_t*>(base + z0.off_rank);
    auto* masks = reinterpret_cast<uint64_t*>(base + plan->front);
    // Candidate c0's bit, then the set bits after it.
    const uint64_t first = select_set_bit(cand, rank, (L.bricks_dense + 63) / 64, c0);
    uint64_t w = first >> 6, bits = cand[w] & (~uint64_t(0) << (first & 63));
    uint64_t sealed = 0;
    for (uint32_t c = c0; c < c1; ++c) {
        while (!bits) bits = cand[++w];
        int32_t bi, bj, bk;
        dense_brick_xyz(w * 64 + uint64_t(__builtin_ctzll(bits)), L.bdims, &bi, &bj, &bk);
        bits &= bits - 1;
        masks[c] = brick_mask(g, s, L, plan->ss, bi, bj, bk, &sealed);
    }
    // The sums of all ranges: the low word's carries go to the high word.
    const uint32_t add = uint32_t(sealed), old = atomic::fetch_add(&plan->sealed_lo, add);
    const uint32_t carry = uint32_t(sealed >> 32) + (uint32_t(old + add) < old ? 1u : 0u);
    if (carry) atomic::fetch_add(&plan->sealed_hi, carry);
    atomic::fetch_add(&plan->classified, c1 - c0);
    return Status::ok;
}

template <class S>
Status init_end(const SceneDesc& s, const Grid& grid, void* mem, LightMesh* out,
                Diagnostic* diag) {
    const InitPlan<S>* live = live_plan<S>(s, mem, grid.precision, "light_mesh_init_end", diag);
    if (!live) return Status::invalid_argument;
    // Every range's masks and sums are in once the count is (acquire: read it first).
    const uint32_t classified = atomic::load_acquire(&live->classified);
    InitPlan<S> plan;
    std::memcpy(static_cast<void*>(&plan), live, sizeof plan);
    if (classified != plan.candidates)
        return fail(diag, Status::invalid_argument,
                    "light_mesh_init_end: %u of %u candidate bricks classified (every one must "
                    "be, once, by light_mesh_init_bricks)",
                    classified, plan.candidates);
    const Lattice<S>& L = plan.L;
    const size_t bytes = plan.bytes;
    char* base = static_cast<char*>(mem);
    const Sizes z0 = layout(L, s.light_count, 0, 0);
    const uint64_t words = (L.bricks_dense + 63) / 64;
    // The candidates' masks into the mesh's node masks, in order, dropping the empty ones from
    // the bitmap. Mask ub goes to off_mask + 8 ub, below candidate c >= ub's at front + 8 c,
    // so no mask is overwritten before it is read.
    auto* bits = reinterpret_cast<uint64_t*>(base + z0.off_bits);
    const auto* masks = reinterpret_cast<const uint64_t*>(base + plan.front);
    auto* node_mask = reinterpret_cast<uint64_t*>(base + z0.off_mask);
    uint64_t bricks = 0, nodes = 0, c = 0;
    for (uint64_t w = 0; w < words; ++w)
        for (uint64_t b = bits[w]; b; b &= b - 1, ++c) {
            const uint64_t m = masks[c];
            if (m) {
                node_mask[bricks++] = m;
                nodes += uint64_t(__builtin_popcountll(m));
            } else {
                bits[w] &= ~(b & -b);
            }
        }
    const Sizes z = layout(L, s.light_count, bricks, nodes);
    if (bytes < z.total)  // the masks fitted, the mesh does not
        return too_small(diag, "light mesh memory",
                         required_bytes(L, s.light_count, bricks, nodes, plan.candidates), bytes);
    auto* d = reinterpret_cast<LightMeshData<S>*>(base);
    auto* brick_rank = reinterpret_cast<uint32_t*>(base + z.off_rank);
    auto* node_first = reinterpret_cast<uint32_t*>(base + z.off_first);
    auto* class_a = reinterpret_cast<uint64_t*>(base + z.off_coord);
    auto* q = reinterpret_cast<uint8_t*>(base + z.off_q);
    auto* uniform = reinterpret_cast<uint32_t*>(base + z.off_uniform);
    auto* cert_state = reinterpret_cast<uint32_t*>(base + z.off_cert_state);
    auto* cert_bits = reinterpret_cast<uint32_t*>(base + z.off_cert_bits);
    // The masks are consumed; the rest of the block may be cleared.
    uint32_t first = 0;
    for (uint64_t ub = 0; ub < bricks; ++ub) {
        node_first[ub] = first;
        first += uint32_t(__builtin_popcountll(node_mask[ub]));
    }
    std::memset(class_a, 0, 8 * size_t(bricks));
    std::memset(uniform, 0, 4 * size_t(bricks));
    std::memset(cert_state, 0, 4 * ((size_t(bricks) + 15) / 16));
    std::memset(cert_bits, 0, 4 * ((size_t(nodes) + 31) / 32));
    uint32_t rank = 0;
    for (uint64_t w = 0; w < words; ++w) {
        brick_rank[w] = rank;
        rank += uint32_t(__builtin_popcountll(bits[w]));
    }
    std::memset(q, 0, size_t(nodes) * s.light_count);
    // The alignment gaps after each array too, so that the mesh's bytes do not depend on what
    // the block held before.
    const size_t ends[][2] = {{sizeof *d, z.off_bits},
                              {z.off_bits + 8 * words, z.off_rank},
                              {z.off_rank + 4 * words, z.off_mask},
                              {z.off_mask + 8 * size_t(bricks), z.off_first},
                              {z.off_first + 4 * size_t(bricks), z.off_coord},
                              {z.off_coord + 8 * size_t(bricks), z.off_uniform},
                              {z.off_uniform + 4 * size_t(bricks), z.off_cert_state},
                              {z.off_cert_state + 4 * ((size_t(bricks) + 15) / 16),
                               z.off_cert_bits},
                              {z.off_cert_bits + 4 * ((size_t(nodes) + 31) / 32), z.off_q},
                              {z.off_q + size_t(nodes) * s.light_count, z.total}};
    for (const auto& gap : ends) std::memset(base + gap[0], 0, gap[1] - gap[0]);

    std::memset(static_cast<void*>(d), 0, sizeof *d);  // the plan goes; no stale bytes stay
    d->origin = L.origin;
    d->h = L.h, d->inv_h = S(1) / L.h, d->r = L.r, d->r2 = L.r * L.r, d->eps = L.eps;
    for (int k = 0; k < 3; ++k) d->dims[k] = L.dims[k], d->bdims[k] = L.bdims[k];
    d->box_implied = lattice_step_implies_boxes(*d);
    d->lights = s.light_count;
    d->bricks = uint32_t(bricks);
    d->brick_bits = bits;
    d->brick_rank = brick_rank;
    d->node_mask = node_mask;
    d->node_first = node_first;
    d->class_a = class_a;
    d->brick_class = uniform;
    d->q = q;
    d->cert_state = cert_state;
    d->cert_bits = cert_bits;
    std::memcpy(static_cast<void*>(&d->sealed), &plan.ss, sizeof plan.ss);

    LightMesh r;
    r.data = d;
    r.precision = grid.precision;
    for (int k = 0; k < 3; ++k) r.dims[k] = uint32_t(L.dims[k]);
    r.light_count = s.light_count;
    r.brick_count = uint32_t(bricks);
    r.stored_nodes = nodes;
    r.sealed_nodes = (uint64_t(plan.sealed_hi) << 32) | plan.sealed_lo;
    r.dense_nodes = uint64_t(L.dims[0]) * uint64_t(L.dims[1]) * uint64_t(L.dims[2]);
    r.bytes = z.total;
    r.dense_bytes = size_t(r.dense_nodes) * s.light_count;
    r.h = plan.h, r.ki = plan.ki, r.r = float(L.r), r.eps = float(L.eps);
    *out = r;
    return Status::ok;
}

template <class S>
Status sealed_camera(const SceneDesc& s, const GridData<S>& g, const LightMeshData<S>& lm,
                     Diagnostic* diag) {
    const SealedSolids<S>& ss = lm.sealed;
    if (!ss.on) return Status::ok;
    const Vec3<S> cam(S(s.camera.from.x), S(s.camera.from.y), S(s.camera.from.z));
    auto refuse = [&](const char* what, const char* kind, uint32_t index) {
        return fail(diag, Status::invalid_argument,
                    "light mesh: the camera at (%g, %g, %g) is %s %s %u, which the mesh left "
                    "out as unreached: build the mesh for this camera, or with "
                    "LightMeshParams::seal_solids = false",
                    double(cam.x), double(cam.y), double(cam.z), what, kind, index);
    };
    for (uint32_t f = 0; f < ss.planar; ++f) {
        const Prim<S>& p = g.prims[ss.planar_id[f]];
        if (ss.dead[f] && !off_dead_sides(p, ss.dead[f], cam, ss.margin))
            return refuse("on the unseen side of", p.kind == prim_polygon ? "polygon" : "triangle",
                          p.source_index);
    }
    const bool in_box = ss.any_sealed && cam.x >= ss.sealed_lo.x && cam.y >= ss.sealed_lo.y &&
                        cam.z >= ss.sealed_lo.z && cam.x <= ss.sealed_hi.x &&
                        cam.y <= ss.sealed_hi.y && cam.z <= ss.sealed_hi.z;
    if (!in_box) return Status::ok;
    for (uint32_t k = 0; k < ss.solids; ++k)
        if (!outside_mesh(ss, k, cam)) return refuse("not outside", "closed mesh", k);
    for (uint32_t w = 0; w < SealedSolids<S>::max_seal_prims / 64; ++w)
        for (uint64_t b = ss.seals[w]; b; b &= b - 1) {
            const uint32_t id = w * 64 + uint32_t(__builtin_ctzll(b));
            const Prim<S>& p = g.prims[id];
            if (!outside_prim(p, cam, ss.margin))
                return refuse("not outside", p.kind == prim_sphere ? "sphere" : "box",
                              p.source_index);
        }
    return Status::ok;
}

Status check(const Grid& grid, Diagnostic* diag) {
    if (!grid.data) return fail(diag, Status::invalid_argument, "light mesh: grid is not built");
    return Status::ok;
}

}  // namespace

Status check_sealed_camera(const SceneDesc& s, const Grid& grid, const LightMesh& mesh,
                           Diagnostic* diag) {
    return grid.precision == Precision::f64
               ? sealed_camera(s, grid_data<double>(grid.data),
                               light_mesh_data<double>(mesh.data), diag)
               : sealed_camera(s, grid_data<float>(grid.data), light_mesh_data<float>(mesh.data),
                               diag);
}

}  // namespace detail

Status light_mesh_required_bytes(const SceneDesc& s, const Grid& grid, const LightMeshParams& lp,
                                 size_t* bytes, Diagnostic* diag) {
    using namespace detail;
    if (!bytes) return fail(diag, Status::invalid_argument, "light_mesh_required_bytes: null");
    if (Status st = check(grid, diag); st != Status::ok) return st;
    return grid.precision == Precision::f64 ? required<double>(s, grid, lp, bytes, diag)
                                            : required<float>(s, grid, lp, bytes, diag);
}

Status light_mesh_init_begin(const SceneDesc& s, const Grid& grid, const LightMeshParams& lp,
                             void* mem, size_t bytes, uint32_t* candidate_bricks,
                             Diagnostic* diag) {
    using namespace detail;
    if (!candidate_bricks)
        return fail(diag, Status::invalid_argument, "light_mesh_init_begin: count is null");
    if (Status st = check(grid, diag); st != Status::ok) return st;
    return grid.precision == Precision::f64
               ? init_begin<double>(s, grid, lp, mem, bytes, candidate_bricks, diag)
               : init_begin<float>(s, grid, lp, mem, bytes, candidate_bricks, diag);
}

Status light_mesh_init_bricks(const SceneDesc& s, const Grid& grid, void* mem,
                              uint32_t candidate_begin, uint32_t candidate_end,
                              Diagnostic* diag) {
    using namespace detail;
    if (Status st = check(grid, diag); st != Status::ok) return st;
    return grid.precision == Precision::f64
               ? init_bricks<double>(s, grid, mem, candidate_begin, candidate_end, diag)
               : init_bricks<float>(s, grid, mem, candidate_begin, candidate_end, diag);
}

Status light_mesh_init_end(const SceneDesc& s, const Grid& grid, void* mem, LightMesh* out,
                           Diagnostic* diag) {
    using namespace detail;
    if (!out) return fail(diag, Status::invalid_argument, "light_mesh_init_end: out is null");
    if (Status st = check(grid, diag); st != Status::ok) return st;
    return grid.precision == Precision::f64 ? init_end<double>(s, grid, mem, out, diag)
                                            : init_end<float>(s, grid, mem, out, diag);
}

Status light_mesh_init(const SceneDesc& s, const Grid& grid, const LightMeshParams& lp,
                       void* mem, size_t bytes, LightMesh* out, Diagnostic* diag) {
    if (!out) return detail::fail(diag, Status::invalid_argument, "light_mesh_init: out is null");
    uint32_t candidates = 0;
    if (Status st = light_mesh_init_begin(s, grid, lp, mem, bytes, &candidates, diag);
        st != Status::ok)
        return st;
    if (Status st = light_mesh_init_bricks(s, grid, mem, 0, candidates, diag); st != Status::ok)
        return st;
    return light_mesh_init_end(s, grid, mem, out, diag);
}

}  // namespace lmm
