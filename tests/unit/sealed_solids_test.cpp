// Sealed solids (geom/sealed_solids.h): the light mesh leaves out the nodes inside opaque
// closed convex solids the camera is outside of. Which meshes count as such solids, which
// nodes are left out (only those clearly inside; every other node the unsealed mesh stores is
// still there), that the pictures stay bit for bit those of the unsealed mesh, and that a
// camera moved into a sealed solid is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <string>
#include <vector>

#include "lmm/scene.h"
// (keep the order above)
#include "geom/distance.h"
#include "geom/grid_data.h"
#include "geom/light_mesh_data.h"
#include "geom/sealed_solids.h"
#include "render_job.h"
#include "test_support.h"

namespace lmm {
namespace {

using detail::Vec3;

// The 6 faces of the box [lo, hi] as quads (shared corners, so every edge pairs up).
void box_faces(test::SceneBuilder& sb, Float3 lo, Float3 hi, uint32_t m, int skip = -1) {
    const float x0 = lo.x, y0 = lo.y, z0 = lo.z, x1 = hi.x, y1 = hi.y, z1 = hi.z;
    const std::vector<std::vector<Float3>> faces = {
        {{x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0}},  // top
        {{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}},  // bottom
        {{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}},  // front
        {{x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0}},  // back
        {{x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1}},  // right
        {{x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0}},  // left
    };
    for (int f = 0; f < 6; ++f)
        if (f != skip) sb.polygon(faces[size_t(f)], m);
}

struct Found {
    uint32_t meshes;
    uint32_t faces;
};

Found sealed_meshes(const test::SceneBuilder& sb) {
    test::BuiltGrid g;
    EXPECT_TRUE(test::build_grid(sb.desc(), Precision::f32, &g));
    const auto& gd = detail::grid_data<float>(g.grid.data);
    const auto ss = detail::find_sealed_solids<float>(sb.desc(), gd, LightMeshParams{}, 1e-4f);
    return {ss.solids, ss.first[ss.solids]};
}

test::SceneBuilder with_camera_at(Float3 from) {
    test::SceneBuilder sb;
    sb.camera = Camera{from, {0, 0, 0}, {0, 1, 0}, 45.0f, 32, 24};
    sb.light({0, 8, 0});
    return sb;
}

TEST(SealedSolids, FindsClosedConvexOpaqueMeshesOnly) {
    {  // a box of 6 quads, and a tetrahedron of 4 triangles
        test::SceneBuilder sb = with_camera_at({0, 2, 10});
        const uint32_t m = sb.material(0.8f);
        box_faces(sb, {-2, -1, -2}, {2, 0, 2}, m);
        const Float3 a{3, 0, 0}, b{5, 0, 0}, c{4, 0, 2}, d{4, 2, 1};
        sb.triangle(a, b, c, m), sb.triangle(a, b, d, m), sb.triangle(b, c, d, m);
        sb.triangle(c, a, d, m);
        const Found f = sealed_meshes(sb);
        EXPECT_EQ(f.meshes, 2u);
        EXPECT_EQ(f.faces, 10u);
    }
    {  // one face missing: open
        test::SceneBuilder sb = with_camera_at({0, 2, 10});
        box_faces(sb, {-2, -1, -2}, {2, 0, 2}, sb.material(0.8f), 2);
        EXPECT_EQ(sealed_meshes(sb).meshes, 0u);
    }
    {  // one face semitransparent: light and rays get in
        test::SceneBuilder sb = with_camera_at({0, 2, 10});
        const uint32_t m = sb.material(0.8f), glass = sb.material(0.2f, 0, 0.5f, 1.0f);
        box_faces(sb, {-2, -1, -2}, {2, 0, 2}, m, 0);
        sb.polygon({{-2, 0, -2}, {-2, 0, 2}, {2, 0, 2}, {2, 0, -2}}, glass);
        EXPECT_EQ(sealed_meshes(sb).meshes, 0u);
    }
    {  // closed but not convex: the top of a cube replaced by a dent of 4 triangles
        test::SceneBuilder sb = with_camera_at({0, 2, 10});
        const uint32_t m = sb.material(0.8f);
        box_faces(sb, {-1, -1, -1}, {1, 1, 1}, m, 0);
        const Float3 apex{0, 0.2f, 0}, p0{-1, 1, -1}, p1{-1, 1, 1}, p2{1, 1, 1}, p3{1, 1, -1};
        sb.triangle(p0, p1, apex, m), sb.triangle(p1, p2, apex, m);
        sb.triangle(p2, p3, apex, m), sb.triangle(p3, p0, apex, m);
        EXPECT_EQ(sealed_meshes(sb).meshes, 0u);
        // The same mesh with the dent pulled out to a roof is convex.
        test::SceneBuilder roof = with_camera_at({0, 2, 10});
        box_faces(roof, {-1, -1, -1}, {1, 1, 1}, roof.material(0.8f), 0);
        const Float3 top{0, 1.5f, 0};
        roof.triangle(p0, p1, top, 0), roof.triangle(p1, p2, top, 0);
        roof.triangle(p2, p3, top, 0), roof.triangle(p3, p0, top, 0);
        EXPECT_EQ(sealed_meshes(roof).meshes, 1u);
    }
    {  // the camera inside the box: its inside is what the camera sees
        test::SceneBuilder sb = with_camera_at({0, -0.5f, 0.5f});
        box_faces(sb, {-2, -1, -2}, {2, 0, 2}, sb.material(0.8f));
        EXPECT_EQ(sealed_meshes(sb).meshes, 0u);
    }
}

// Lattice coordinates of every stored node of a mesh.
template <class S>
std::vector<uint64_t> stored_keys(const detail::LightMeshData<S>& m) {
    std::vector<uint64_t> out;
    for (uint32_t ub = 0; ub < m.bricks; ++ub) {
        int32_t b[3];
        m.brick_xyz(ub, &b[0], &b[1], &b[2]);
        for (int nb = 0; nb < 64; ++nb)
            if ((m.node_mask[ub] >> nb) & 1)
                out.push_back((uint64_t(4 * b[2] + (nb >> 4)) << 40) |
                              (uint64_t(4 * b[1] + ((nb >> 2) & 3)) << 20) |
                              uint64_t(4 * b[0] + (nb & 3)));
    }
    std::sort(out.begin(), out.end());
    return out;
}

// Signed distance of x to fig1's and fig5's solids (negative inside), written out here: the
// opaque spheres' centre distances and the floor slab [-6, 6] x [-0.5, 0] x [-5, 5].
double inside_depth(const SceneDesc& sc, const Vec3<double>& x) {
    double depth = 1e30;
    for (uint32_t k = 0; k < sc.sphere_count; ++k) {
        const Sphere& s = sc.spheres[k];
        if (sc.materials[s.material].t != 0) continue;
        const double dx = x.x - s.centre.x, dy = x.y - s.centre.y, dz = x.z - s.centre.z;
        depth = std::min(depth, std::sqrt(dx * dx + dy * dy + dz * dz) - double(s.radius));
    }
    const double slab = std::max({-6.0 - x.x, x.x - 6.0, -0.5 - x.y, x.y, -5.0 - x.z, x.z - 5.0});
    return std::min(depth, slab);
}

// Whether x lies on a side of planar primitive p that no ray reaches: the open half-space on
// x's side of p's plane holds neither the camera, nor a light, nor a corner of any other
// primitive's box.
bool on_dead_side(const SceneDesc& sc, const detail::GridData<double>& g, uint32_t id,
                  const Vec3<double>& x) {
    const detail::Prim<double>& p = g.prims[id];
    Vec3<double> n = p.a;
    double d = p.b.x;
    if (p.kind == detail::prim_triangle) {
        const Vec3<double> c = cross(p.b, p.c);
        n = c * (1.0 / std::sqrt(dot(c, c))), d = dot(n, p.a);
    }
    const double side = dot(n, x) - d > 0 ? 1.0 : -1.0, m = 1e-3;
    const Vec3<double> cam(sc.camera.from.x, sc.camera.from.y, sc.camera.from.z);
    if (side * (dot(n, cam) - d) > -m) return false;
    for (uint32_t li = 0; li < sc.light_count; ++li) {
        const Float3& lp = sc.lights[li].position;
        if (side * (dot(n, Vec3<double>(lp.x, lp.y, lp.z)) - d) > m) return false;
    }
    for (uint32_t q = 0; q < g.prim_count; ++q) {
        if (q == id) continue;
        for (int corner = 0; corner < 8; ++corner) {
            const Vec3<double> y((corner & 1) ? g.prims[q].hi.x : g.prims[q].lo.x,
                                 (corner & 2) ? g.prims[q].hi.y : g.prims[q].lo.y,
                                 (corner & 4) ? g.prims[q].hi.z : g.prims[q].lo.z);
            if (side * (dot(n, y) - d) > m) return false;
        }
    }
    return true;
}

// On fig1 and fig5 (floor slab of 6 quads, opaque spheres) the sealed mesh stores every node
// of the unsealed one but those that no shaded point can use, at least a quarter fewer (a
// third with unseen sides culled): each node it leaves out lies clearly inside a solid or,
// with culling, for every primitive within r of it (by brute force over the primitives), on
// an unseen side of a planar one (both judged here by their own formulas).
TEST(SealedSolids, LeaveOutOnlyNodesNoRayReaches) {
    for (const bool cull : {false, true})
    for (const char* name : {"fig1.nff", "fig5.nff"}) {
        nff::NffScene nff;
        ASSERT_TRUE(test::load_scene(name, &nff));
        const SceneDesc sc = nff.desc();
        test::BuiltGrid g;
        ASSERT_TRUE(test::build_grid(sc, Precision::f64, &g));
        const auto& gd = detail::grid_data<double>(g.grid.data);
        test::BuiltMesh sealed, open;
        ASSERT_TRUE(
            test::build_mesh(sc, g.grid, 0.15f, 2.0f, Path::reference, &sealed, true, cull));
        ASSERT_TRUE(test::build_mesh(sc, g.grid, 0.15f, 2.0f, Path::reference, &open, false));
        const auto& ms = detail::light_mesh_data<double>(sealed.mesh.data);
        const auto& mo = detail::light_mesh_data<double>(open.mesh.data);
        EXPECT_EQ(open.mesh.sealed_nodes, 0u);
        EXPECT_EQ(sealed.mesh.stored_nodes + sealed.mesh.sealed_nodes, open.mesh.stored_nodes);
        if (cull) EXPECT_LT(3 * sealed.mesh.stored_nodes, 2 * open.mesh.stored_nodes) << name;
        else EXPECT_LT(4 * sealed.mesh.stored_nodes, 3 * open.mesh.stored_nodes) << name;
        const std::vector<uint64_t> ks = stored_keys(ms), ko = stored_keys(mo);
        EXPECT_TRUE(std::includes(ko.begin(), ko.end(), ks.begin(), ks.end())) << name;
        std::vector<uint64_t> gone;
        std::set_difference(ko.begin(), ko.end(), ks.begin(), ks.end(), std::back_inserter(gone));
        ASSERT_EQ(gone.size(), sealed.mesh.sealed_nodes);
        const double margin = ms.sealed.margin;
        auto at = [&ms](uint64_t key) {
            return ms.node(int32_t(key & 0xfffff), int32_t((key >> 20) & 0xfffff),
                           int32_t(key >> 40));
        };
        size_t inside = 0, dead = 0;
        for (uint64_t key : gone) {
            const Vec3<double> x = at(key);
            if (inside_depth(sc, x) < -margin) {
                ++inside;
                continue;
            }
            bool all_dead = true;
            for (uint32_t id = 0; id < gd.prim_count && all_dead; ++id) {
                if (detail::distance_to_prim(gd, sc, gd.prims[id], x) > ms.r) continue;
                const uint32_t kind = gd.prims[id].kind;
                all_dead = (kind == detail::prim_polygon || kind == detail::prim_triangle) &&
                           on_dead_side(sc, gd, id, x);
            }
            EXPECT_TRUE(all_dead) << name << ": node (" << x.x << ", " << x.y << ", " << x.z
                                  << ") left out, but a primitive within r sees it";
            dead += all_dead;
        }
        EXPECT_GT(inside, 0u) << name;
        if (cull) EXPECT_GT(dead, 0u) << name;
        else EXPECT_EQ(dead, 0u) << name;
        // And no node kept lies deep inside.
        for (uint64_t key : ks)
            EXPECT_GT(inside_depth(sc, at(key)), -2 * margin) << name << ": kept inside";
        std::printf("%s h=0.15%s: %llu nodes stored, %zu left out inside solids, %zu by "
                    "unseen sides (of %llu)\n",
                    name, cull ? " culled" : "", (unsigned long long)sealed.mesh.stored_nodes,
                    inside, dead,
                    (unsigned long long)open.mesh.stored_nodes);
    }
}

host::JobOptions job(Path path, bool cull, float h = 0.15f, float ki = 2.0f) {
    host::JobOptions o;
    o.method = Method::lmm;
    o.path = path;
    o.h = h, o.ki = ki;
    o.cull_unseen_sides = cull;
    o.threads = 2;
    return o;
}

void expect_same_picture(const SceneDesc& sc, const host::JobOptions& base,
                         const std::string& name) {
    host::Prepared ps, po;
    host::Frame fs, fo;
    std::string err;
    host::JobOptions o = base;
    o.seal_solids = true;
    ASSERT_TRUE(host::run(sc, o, &ps, &fs, &err)) << name << ": " << err;
    o.seal_solids = false, o.cull_unseen_sides = false;
    ASSERT_TRUE(host::run(sc, o, &po, &fo, &err)) << name << ": " << err;
    ASSERT_EQ(fs.rgb.size(), fo.rgb.size());
    size_t differ = 0;
    for (size_t k = 0; k < fs.rgb.size(); ++k)
        differ += std::memcmp(&fs.rgb[k], &fo.rgb[k], sizeof(float)) != 0;
    EXPECT_EQ(differ, 0u) << name << ": channels differ (" << ps.mesh.sealed_nodes
                          << " nodes sealed)";
    // Points that rounding puts on an unreached side find no node left and take shadow rays
    // (sealed_solids.h): the counts may differ, the pictures may not.
    if (fs.stats.lmm_fallbacks != fo.stats.lmm_fallbacks)
        std::printf("%s: %llu fallbacks sealed, %llu unsealed\n", name.c_str(),
                    (unsigned long long)fs.stats.lmm_fallbacks,
                    (unsigned long long)fo.stats.lmm_fallbacks);
}

// Bit for bit the pictures of the unsealed mesh, with unseen sides culled or not: the paper
// scenes (also with 4 lights, at h = 0.05 and 0.3, kI = 1 and 3, and on the reference path),
// the SPD scenes, and the box and tetrahedron above with a sphere and a box poking out of
// the box.
TEST(SealedSolids, PicturesAreThoseOfTheUnsealedMesh) {
    for (const bool cull : {false, true})
    for (const char* name : {"fig1.nff", "fig5.nff"}) {
        nff::NffScene nff;
        ASSERT_TRUE(test::load_scene(name, &nff));
        nff.camera.width = 160, nff.camera.height = 120;
        expect_same_picture(nff.desc(), job(Path::simd, cull), name);
        expect_same_picture(nff.desc(), job(Path::simd, cull, 0.05f), std::string(name) + " h 0.05");
        expect_same_picture(nff.desc(), job(Path::simd, cull, 0.3f), std::string(name) + " h 0.3");
        expect_same_picture(nff.desc(), job(Path::simd, cull, 0.15f, 1.0f), std::string(name) + " kI 1");
        expect_same_picture(nff.desc(), job(Path::simd, cull, 0.15f, 3.0f), std::string(name) + " kI 3");
        nff::NffScene small = nff;
        small.camera.width = 80, small.camera.height = 60;
        expect_same_picture(small.desc(), job(Path::reference, cull), std::string(name) + " reference");
        const PointLight l = nff.lights.at(0);
        nff.lights.clear();
        for (int k = 0; k < 4; ++k) {
            const float a = 1.57079633f * float(k);
            nff.lights.push_back({{l.position.x + 3 * std::cos(a), l.position.y,
                                   l.position.z + 3 * std::sin(a)},
                                  {0.3f, 0.3f, 0.3f}});
        }
        expect_same_picture(nff.desc(), job(Path::simd, cull), std::string(name) + " 4 lights");
    }
    for (const bool cull : {false, true})
    for (const char* name : {"balls.nff", "gears.nff", "tetra.nff"}) {
        nff::NffScene nff;
        ASSERT_TRUE(test::load_scene(name, &nff));
        nff.camera.width = 96, nff.camera.height = 96;
        expect_same_picture(nff.desc(), job(Path::simd, cull), name);
    }
    test::SceneBuilder sb = with_camera_at({1, 3, 8});
    const uint32_t m = sb.material(0.8f, 0.2f), red = sb.material(0.7f, 0.3f, 0, 1, {1, 0.2f, 0.2f});
    box_faces(sb, {-2, -1, -2}, {2, 0, 2}, m);
    const Float3 a{3, 0, 0}, b{5, 0, 0}, c{4, 0, 2}, d{4, 2, 1};
    sb.triangle(a, b, c, m), sb.triangle(a, b, d, m), sb.triangle(b, c, d, m);
    sb.triangle(c, a, d, m);
    sb.sphere({0, 0, 0}, 0.8f, red);
    sb.box({-1.5f, -0.5f, -1.5f}, {-0.5f, 0.6f, -0.5f}, red);
    sb.light({-3, 5, 3}), sb.light({3, 4, 2}, {0.5f, 0.5f, 0.5f});
    sb.camera.width = 96, sb.camera.height = 72;
    for (const bool cull : {false, true})
    for (Path path : {Path::simd, Path::reference}) {
        host::Prepared p;
        host::Frame f;
        std::string err;
        ASSERT_TRUE(host::run(sb.desc(), job(path, cull), &p, &f, &err)) << err;
        EXPECT_GT(p.mesh.sealed_nodes, 0u);
        expect_same_picture(sb.desc(), job(path, cull), path == Path::simd ? "box simd" : "box ref");
    }
}

// A mesh built for a camera outside the box serves any camera outside every solid it sealed
// (and, with unseen sides culled, out of their half-spaces), and refuses, by name, any other;
// built for a camera inside, it sealed less and renders.
TEST(SealedSolids, CameraInsideASealedSolidIsRefused) {
    test::SceneBuilder sb = with_camera_at({0, 3, 8});
    sb.camera.at = {0, 0, -1};  // never along up from the cameras below
    const uint32_t m = sb.material(0.8f);
    box_faces(sb, {-2, -1, -2}, {2, 0, 2}, m);
    sb.sphere({3, 1, 0}, 1.0f, m);
    sb.camera.width = 16, sb.camera.height = 12;
    const SceneDesc sc = sb.desc();
    test::BuiltGrid g;
    ASSERT_TRUE(test::build_grid(sc, Precision::f32, &g));
    test::BuiltMesh mesh;
    ASSERT_TRUE(test::build_mesh(sc, g.grid, 0.15f, 2.0f, Path::simd, &mesh));
    EXPECT_GT(mesh.mesh.sealed_nodes, 0u);
    RenderParams rp;
    rp.method = Method::lmm;
    std::vector<float> rgb(16 * 12 * 3);
    auto render_from = [&](Float3 from, const LightMesh& lm, Diagnostic* d) {
        SceneDesc moved = sc;
        moved.camera.from = from;
        return render_rows(moved, g.grid, &lm, rp, 0, 12, rgb.data(), nullptr, 0, nullptr, d);
    };
    Diagnostic d;
    EXPECT_EQ(render_from({0, 3, 8}, mesh.mesh, &d), Status::ok) << d.message;
    EXPECT_EQ(render_from({1, 4, 6}, mesh.mesh, &d), Status::ok) << d.message;
    // Below the box: sealing alone leaves the bottom's outer side its nodes; with unseen
    // sides culled they are left out (nothing lies below) and that camera is refused.
    EXPECT_EQ(render_from({0, -3, 5}, mesh.mesh, &d), Status::ok) << d.message;
    test::BuiltMesh culled;
    ASSERT_TRUE(test::build_mesh(sc, g.grid, 0.15f, 2.0f, Path::simd, &culled, true, true));
    EXPECT_GT(culled.mesh.sealed_nodes, mesh.mesh.sealed_nodes);
    EXPECT_EQ(render_from({1, 4, 6}, culled.mesh, &d), Status::ok) << d.message;
    EXPECT_EQ(render_from({0, -3, 5}, culled.mesh, &d), Status::invalid_argument);
    EXPECT_NE(std::string(d.message).find("polygon 1"), std::string::npos) << d.message;
    EXPECT_EQ(render_from({0, -0.5f, 0}, mesh.mesh, &d), Status::invalid_argument);
    EXPECT_NE(std::string(d.message).find("closed mesh 0"), std::string::npos) << d.message;
    EXPECT_EQ(render_from({3, 1, 0.5f}, mesh.mesh, &d), Status::invalid_argument);
    EXPECT_NE(std::string(d.message).find("sphere 0"), std::string::npos) << d.message;
    // On the surface is not clearly outside either.
    EXPECT_EQ(render_from({0, 0, 0.5f}, mesh.mesh, &d), Status::invalid_argument);
    // Built for the camera inside the box: only the sphere is sealed, and the render runs.
    SceneDesc inside = sc;
    inside.camera.from = {0, -0.5f, 0};
    test::BuiltMesh mi;
    ASSERT_TRUE(test::build_mesh(inside, g.grid, 0.15f, 2.0f, Path::simd, &mi));
    EXPECT_GT(mi.mesh.sealed_nodes, 0u);
    EXPECT_LT(mi.mesh.sealed_nodes, mesh.mesh.sealed_nodes);
    EXPECT_EQ(render_from({0, -0.5f, 0}, mi.mesh, &d), Status::ok) << d.message;
    // Without sealing every camera renders.
    test::BuiltMesh none;
    ASSERT_TRUE(test::build_mesh(sc, g.grid, 0.15f, 2.0f, Path::simd, &none, false));
    EXPECT_EQ(none.mesh.sealed_nodes, 0u);
    EXPECT_EQ(render_from({3, 1, 0.5f}, none.mesh, &d), Status::ok) << d.message;
}

}  // namespace
}  // namespace lmm
