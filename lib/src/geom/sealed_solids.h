// Sealed solids: opaque closed convex solids with the camera outside, whose inside no ray
// reaches. SPEC section 3 stores only the nodes a surface point can use; a node inside such a
// solid serves no shaded point, so the light mesh does not store it.
//
// Why no shaded point P can use a node x inside solid C (by a margin):
// - P on C's surface is reached from outside (the camera is outside, C is opaque, so no ray
//   refracts into it); its normal, turned to the ray, points out of C, and a convex solid lies
//   behind each of its tangent planes: x fails step 2.
// - P anywhere else is outside C (a point inside C is not reached either), so the segment
//   from P to x enters C and crosses its surface: x fails step 3.
// The solids: opaque spheres and boxes, and closed convex meshes of opaque polygons and
// triangles (every edge shared by exactly two faces, with equal end points; all vertices
// behind every face's plane). The one exception is rounding at a mesh's edges: a ray or
// segment that passes within rounding of the edge between two faces may slip through both.
// Spheres and boxes have no such edges (a sphere has none; a box is one primitive). Paper
// scenes and SPD scenes render the same pictures with and without sealing (SealedSolids
// tests); LightMeshParams::seal_solids turns it off.
//
// A mesh sealed for one camera serves another only if that camera is outside every solid it
// sealed: render_rows checks (check_sealed_camera).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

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
    Vec3<S> camera{S(0), S(0), S(0)};  // the eye it was done for
    S margin = S(0);        // inside or outside by more than this
    uint32_t solids = 0;    // sealed meshes
    uint32_t first[max_solids + 1] = {};  // planes of mesh k: [first[k], first[k + 1])
    Vec3<S> lo[max_solids], hi[max_solids];  // their bounding boxes
    Vec3<S> n[max_faces];   // face planes, oriented out: n.x - d > 0 outside
    S d[max_faces];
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

/// Whether x lies clearly outside sealed mesh k.
template <class S>
bool outside_mesh(const SealedSolids<S>& ss, uint32_t k, const Vec3<S>& x) {
    for (uint32_t f = ss.first[k]; f < ss.first[k + 1]; ++f)
        if (dot(ss.n[f], x) - ss.d[f] > ss.margin) return true;
    return false;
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

/// The sealed solids of the scene for its camera: finds the closed convex opaque meshes
/// (spheres and boxes are judged per primitive, by solid_prim and outside_prim).
template <class S>
SealedSolids<S> find_sealed_solids(const SceneDesc& s, const GridData<S>& g, bool on, S eps) {
    using SS = SealedSolids<S>;
    SS ss;
    ss.on = on;
    ss.camera = Vec3<S>(S(s.camera.from.x), S(s.camera.from.y), S(s.camera.from.z));
    ss.margin = eps + S(1e-5) * g.extent;
    if (!on) return ss;
    uint32_t face[SS::max_faces];
    int nf = 0;
    for (uint32_t id = 0; id < g.prim_count; ++id) {
        const uint32_t kind = g.prims[id].kind;
        if (kind != prim_polygon && kind != prim_triangle) continue;
        if (nf == SS::max_faces) return ss;
        face[nf++] = id;
    }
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
            Vec3<S> n = p.kind == prim_polygon ? p.a : normalize(cross(p.b, p.c));
            S d = p.kind == prim_polygon ? p.b.x : dot(n, p.a);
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
        // Kept only when the camera is clearly outside.
        if (outside_mesh(ss, ss.solids, ss.camera)) ++ss.solids;
    }
    return ss;
}

/// Whether the scene's camera may render with `mesh`: outside every solid the mesh sealed
/// (invalid_argument naming the solid otherwise). Costs O(primitives) when the camera moved.
Status check_sealed_camera(const SceneDesc& s, const Grid& grid, const LightMesh& mesh,
                           Diagnostic* diag);

}  // namespace lmm::detail
