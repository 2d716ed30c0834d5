// Parts of the scene that no ray reaches, whose light-mesh nodes no shaded point can use
// (SPEC section 3 stores only the nodes a surface point can use), so the light mesh leaves
// them out:
// - Sealed solids: opaque spheres and boxes, and closed convex meshes of opaque polygons and
//   triangles (every edge shared by exactly two faces, with equal end points; every vertex
//   behind every face's plane), with the camera and the lights outside. No node inside one
//   is stored. A point P on the solid's surface is reached from outside (the camera is
//   outside and no ray refracts into an opaque solid), so its normal, turned to the ray,
//   points out, and a convex solid lies behind each of its tangent planes: the node fails
//   step 2. Any other P is outside, so the segment from P to the node enters the solid and
//   crosses its surface: step 3.
// - Dead sides (only with LightMeshParams::cull_unseen_sides): a side of a planar primitive's
//   plane whose open half-space holds no part of any primitive (by bounding boxes), no light
//   and not the camera. A ray reaches a side only
//   from an origin in its half-space (a straight ray that leaves it never comes back), so no
//   shaded point lies on a dead side; and a point of a planar primitive sees only nodes in
//   front of it, on the side its ray came from. A node near only dead sides is not stored.
// The exception is rounding: where a surface touches a solid (a sphere on a floor slab), a
// ray's spawn offset can cross the thin gap, start inside the solid and shade a point of its
// inner side; likewise a ray grazing an edge between two faces may slip through both. Such a
// point finds no node left and takes shadow rays. With the lights outside the solid both ways
// see it dark; fig1 with 4 lights at 640x480 has 2 such points of 352184, and every picture of
// the SealedSolids tests and the demo checks is bit for bit the unsealed mesh's.
// LightMeshParams::seal_solids turns all of this off. Dead sides depend on where the camera
// is far more than solids do (an orbit around fig1 passes through the half-spaces behind its
// floor's sides), so they are off unless asked for: they suit a mesh built for every frame.
//
// A mesh sealed for one camera serves another only if that camera is outside every solid it
// sealed and out of every dead side's half-space: render_rows checks (check_sealed_camera).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "geom/grid_data.h"
#include "lmm/light_mesh.h"
#include "lmm/scene.h"

namespace lmm::detail {

template <class S>
struct SealedSolids {
    // Meshes are sought only in scenes of at most max_faces polygons and triangles, each of
    // at most max_face_vertices, so that the search needs no memory and stays cheap beside the
    // node set (it compares every edge with every other). Spheres and boxes seal in any scene.
    static constexpr int max_faces = 64, max_face_vertices = 16, max_solids = 16;
    bool on = false;        // sealing asked for
    // A box around every sealed solid (grown by the margin): a camera outside it is outside
    // them all. The mesh does not record the camera it was built for, so that its bytes are
    // the same for every camera outside the solids (lmm-scaling checks them).
    Vec3<S> sealed_lo{S(0), S(0), S(0)}, sealed_hi{S(0), S(0), S(0)};
    bool any_sealed = false;
    S margin = S(0);        // inside or outside by more than this
    uint32_t solids = 0;    // sealed meshes
    uint32_t first[max_solids + 1] = {};  // planes of mesh k: [first[k], first[k + 1])
    Vec3<S> lo[max_solids], hi[max_solids];  // their bounding boxes
    Vec3<S> n[max_faces];   // face planes, oriented out: n.x - d > 0 outside
    S d[max_faces];
    // Opaque spheres and boxes that seal (ids below max_seal_prims; above, none seal).
    static constexpr uint32_t max_seal_prims = 4096;
    uint64_t seals[max_seal_prims / 64] = {};
    bool seals_prim(uint32_t id) const {
        return id < max_seal_prims && ((seals[id / 64] >> (id % 64)) & 1u);
    }
    // Dead (unseen) sides of the planar primitives, with cull_unseen_sides: a side of a plane
    // whose open half-space holds no part of any primitive (by bounding box), no light and
    // not the camera. A ray reaches a side only from an origin in that half-space (a straight
    // ray that leaves it never comes back), so no shaded point lies on a dead side, and a node
    // on a dead side of p cannot use p: a point of p sees nodes in front of it, on the side
    // its ray came from.
    uint32_t planar = 0;               // planar primitives listed (0: none analysed)
    uint32_t planar_id[max_faces];     // their ids, ascending
    uint8_t dead[max_faces];           // bit 0: side n.x - d > 0 dead, bit 1: side < 0 dead

    void add_to_box(const Vec3<S>& lo, const Vec3<S>& hi) {
        const Vec3<S> m3(margin, margin, margin);
        sealed_lo = any_sealed ? vmin(sealed_lo, lo - m3) : lo - m3;
        sealed_hi = any_sealed ? vmax(sealed_hi, hi + m3) : hi + m3;
        any_sealed = true;
    }

    /// Dead sides of primitive id (0 when it is not listed).
    uint8_t dead_sides(uint32_t id) const {
        uint32_t lo = 0, hi = planar;
        while (lo < hi) {
            const uint32_t mid = (lo + hi) / 2;
            if (planar_id[mid] < id) lo = mid + 1;
            else hi = mid;
        }
        return lo < planar && planar_id[lo] == id ? dead[lo] : uint8_t(0);
    }
};

/// Whether point x lies clearly outside an opaque sphere or box primitive (by the margin).
template <class S>
bool outside_prim(const Prim<S>& p, const Vec3<S>& x, S m) {
    if (p.kind == prim_sphere) {
        const Vec3<S> v = x - p.a;
        return dot(v, v) > (p.b.x + m) * (p.b.x + m);
    }
    for (int a = 0; a < 3; ++a)
        if (x[a] < p.a[a] - m || x[a] > p.b[a] + m) return true;
    return false;
}

/// Whether p can seal: an opaque sphere or box.
template <class S>
bool solid_prim(const Prim<S>& p) {
    return (p.kind == prim_sphere || p.kind == prim_box) && p.transmit == S(0);
}

/// Whether every light of the scene passes `outside` (a light inside a solid would light its
/// inside nodes; see the contact case at the top).
template <class S, class F>
bool lights_pass(const SceneDesc& s, F&& outside) {
    for (uint32_t li = 0; li < s.light_count; ++li) {
        const Float3& lp = s.lights[li].position;
        if (!outside(Vec3<S>(S(lp.x), S(lp.y), S(lp.z)))) return false;
    }
    return true;
}

/// Whether x lies clearly outside sealed mesh k.
template <class S>
bool outside_mesh(const SealedSolids<S>& ss, uint32_t k, const Vec3<S>& x) {
    for (uint32_t f = ss.first[k]; f < ss.first[k + 1]; ++f)
        if (dot(ss.n[f], x) - ss.d[f] > ss.margin) return true;
    return false;
}

/// Whether x lies clearly out of the half-spaces of planar primitive p's dead sides.
template <class S>
bool off_dead_sides(const Prim<S>& p, uint8_t dead, const Vec3<S>& x, S m) {
    Vec3<S> n;
    S d;
    plane_of(p, &n, &d);
    const S v = dot(n, x) - d;
    return !((dead & 1) && v > -m) && !((dead & 2) && v < m);
}

/// The vertices of face prim p (a polygon or triangle) from the scene's arrays.
template <class S>
int face_vertices(const SceneDesc& s, const Prim<S>& p, const Float3** v) {
    if (p.kind == prim_triangle) {
        const Triangle& t = s.triangles[p.source_index];
        for (int k = 0; k < 3; ++k) v[k] = &t.v[k];
        return 3;
    }
    const Polygon& poly = s.polygons[p.source_index];
    if (poly.count > uint32_t(SealedSolids<S>::max_face_vertices)) return -1;
    for (uint32_t k = 0; k < poly.count; ++k) v[k] = &s.polygon_vertices[poly.first + k];
    return int(poly.count);
}

inline bool same_point(const Float3& a, const Float3& b) {
    return a.x == b.x && a.y == b.y && a.z == b.z;
}

/// Fills the dead sides (SealedSolids::dead) of the planar primitives face[0 .. nf) (ids
/// ascending): every side's half-space against the camera and every primitive's bounding box,
/// which may touch the plane but not cross it by more than the margin. Skipped (nothing dead)
/// when that would take more than about 2^20 box tests.
template <class S>
void find_dead_sides(const SceneDesc& s, const GridData<S>& g, const uint32_t* face, int nf,
                     const Vec3<S>& camera, SealedSolids<S>* ss) {
    if (uint64_t(nf) * g.prim_count > (uint64_t(1) << 20)) return;
    const S m = ss->margin;
    for (int f = 0; f < nf; ++f) {
        Vec3<S> n;
        S d;
        plane_of(g.prims[face[f]], &n, &d);
        // Highest and lowest n.x - d over every other primitive's box, and the camera's.
        S top = -std::numeric_limits<S>::infinity(), bottom = std::numeric_limits<S>::infinity();
        for (uint32_t id = 0; id < g.prim_count; ++id) {
            if (id == face[f]) continue;
            const Prim<S>& q = g.prims[id];
            const Vec3<S> c = (q.lo + q.hi) * S(0.5), e = (q.hi - q.lo) * S(0.5);
            const S mid = dot(n, c) - d,
                    reach = std::fabs(n.x) * e.x + std::fabs(n.y) * e.y + std::fabs(n.z) * e.z;
            top = std::max(top, mid + reach), bottom = std::min(bottom, mid - reach);
        }
        // The lights too, though no ray starts at a light: a point that rounding puts on a
        // dead side (sealed_solids.h, the contact case) then sees the dark side of p either
        // way, by its nodes or by shadow rays.
        for (uint32_t li = 0; li < s.light_count; ++li) {
            const Float3& lp = s.lights[li].position;
            const S v = dot(n, Vec3<S>(S(lp.x), S(lp.y), S(lp.z))) - d;
            top = std::max(top, v), bottom = std::min(bottom, v);
        }
        const S cam = dot(n, camera) - d;
        uint8_t dead = 0;
        if (top <= m && cam < -m) dead |= 1;     // nothing above the plane
        if (bottom >= -m && cam > m) dead |= 2;  // nothing below
        ss->planar_id[ss->planar] = face[f];
        ss->dead[ss->planar++] = dead;
    }
}

/// The sealed solids of the scene for its camera, as lp asks (seal_solids; and the dead sides
/// with cull_unseen_sides): the sealing spheres and boxes (solid_prim, camera and lights
/// outside), the closed convex opaque meshes, the dead sides. Both the size query and init
/// call it, so that they walk the same node set.
template <class S>
SealedSolids<S> find_sealed_solids(const SceneDesc& s, const GridData<S>& g,
                                   const LightMeshParams& lp, S eps) {
    const bool on = lp.seal_solids, dead_sides = lp.seal_solids && lp.cull_unseen_sides;
    using SS = SealedSolids<S>;
    SS ss;
    // Every byte defined, padding too: the mesh's bytes must not depend on the stack.
    std::memset(static_cast<void*>(&ss), 0, sizeof ss);
    ss.on = on;
    const Vec3<S> camera(S(s.camera.from.x), S(s.camera.from.y), S(s.camera.from.z));
    ss.margin = eps + S(1e-5) * g.extent;
    if (!on) return ss;
    for (uint32_t id = 0; id < std::min(g.prim_count, SS::max_seal_prims); ++id) {
        const Prim<S>& p = g.prims[id];
        auto outside = [&](const Vec3<S>& x) { return outside_prim(p, x, ss.margin); };
        if (solid_prim(p) && outside(camera) && lights_pass<S>(s, outside)) {
            ss.seals[id / 64] |= uint64_t(1) << (id % 64);
            ss.add_to_box(p.lo, p.hi);
        }
    }
    uint32_t face[SS::max_faces] = {};
    int nf = 0;
    for (uint32_t id = 0; id < g.prim_count; ++id) {
        const uint32_t kind = g.prims[id].kind;
        if (kind != prim_polygon && kind != prim_triangle) continue;
        if (nf == SS::max_faces) return ss;
        face[nf++] = id;
    }
    if (dead_sides) find_dead_sides(s, g, face, nf, camera, &ss);
    const Float3* fv[SS::max_faces][SS::max_face_vertices];
    int nv[SS::max_faces];
    for (int f = 0; f < nf; ++f)
        if ((nv[f] = face_vertices(s, g.prims[face[f]], fv[f])) < 0) return ss;
    // Faces joined by shared edges (union-find), and those with an edge not shared by exactly
    // one other face (open).
    int parent[SS::max_faces];
    bool open[SS::max_faces] = {};
    for (int f = 0; f < nf; ++f) parent[f] = f;
    auto root = [&parent](int f) {
        while (parent[f] != f) f = parent[f] = parent[parent[f]];
        return f;
    };
    for (int f = 0; f < nf; ++f)
        for (int e = 0; e < nv[f]; ++e) {
            const Float3 &a = *fv[f][e], &b = *fv[f][(e + 1) % nv[f]];
            int shared = 0, with = -1;
            for (int o = 0; o < nf; ++o) {
                if (o == f) continue;
                for (int k = 0; k < nv[o]; ++k) {
                    const Float3 &c = *fv[o][k], &dv = *fv[o][(k + 1) % nv[o]];
                    if ((same_point(a, c) && same_point(b, dv)) ||
                        (same_point(a, dv) && same_point(b, c)))
                        ++shared, with = o;
                }
            }
            if (shared != 1) open[f] = true;
            else parent[root(f)] = root(with);
        }
    const S tol = S(1e-5) * g.extent;
    for (int r0 = 0; r0 < nf; ++r0) {
        if (root(r0) != r0) continue;
        // The mesh of root r0: closed, opaque, at least 4 faces.
        int members[SS::max_faces], nm = 0;
        bool ok = true;
        Vec3<S> c(S(0), S(0), S(0));
        int corners = 0;
        for (int f = 0; f < nf; ++f) {
            if (root(f) != r0) continue;
            members[nm++] = f;
            ok = ok && !open[f] && g.prims[face[f]].transmit == S(0);
            for (int k = 0; k < nv[f]; ++k, ++corners)
                c = c + Vec3<S>(S(fv[f][k]->x), S(fv[f][k]->y), S(fv[f][k]->z));
        }
        if (!ok || nm < 4 || ss.solids == uint32_t(SS::max_solids)) continue;
        c = c * (S(1) / S(corners));
        // Face planes turned out (the centre behind them), then convexity: every vertex
        // behind every plane.
        const uint32_t base = ss.first[ss.solids];
        Vec3<S> lo = c, hi = c;
        for (int t = 0; t < nm && ok; ++t) {
            const Prim<S>& p = g.prims[face[members[t]]];
            Vec3<S> n;
            S d;
            plane_of(p, &n, &d);
            const S side = dot(n, c) - d;
            if (std::fabs(side) <= tol) ok = false;
            if (side > S(0)) n = -n, d = -d;
            ss.n[base + uint32_t(t)] = n, ss.d[base + uint32_t(t)] = d;
            lo = vmin(lo, p.lo), hi = vmax(hi, p.hi);
        }
        for (int t = 0; t < nm && ok; ++t)
            for (int u = 0; u < nm && ok; ++u)
                for (int k = 0; k < nv[members[u]] && ok; ++k) {
                    const Float3& v = *fv[members[u]][k];
                    const Vec3<S> x(S(v.x), S(v.y), S(v.z));
                    ok = dot(ss.n[base + uint32_t(t)], x) - ss.d[base + uint32_t(t)] <= tol;
                }
        if (!ok) continue;
        ss.first[ss.solids + 1] = base + uint32_t(nm);
        ss.lo[ss.solids] = lo, ss.hi[ss.solids] = hi;
        // Kept only when the camera and the lights are clearly outside.
        auto outside = [&](const Vec3<S>& x) { return outside_mesh(ss, ss.solids, x); };
        if (outside(camera) && lights_pass<S>(s, outside)) ss.add_to_box(lo, hi), ++ss.solids;
    }
    return ss;
}

/// Whether the scene's camera may render with `mesh`: outside every solid the mesh sealed and
/// out of every dead side's half-space (invalid_argument naming the solid or side otherwise).
/// O(1) for a camera outside the box of the sealed solids, else O(sealed primitives).
Status check_sealed_camera(const SceneDesc& s, const Grid& grid, const LightMesh& mesh,
                           Diagnostic* diag);

}  // namespace lmm::detail
