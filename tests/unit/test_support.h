// Shared helpers of the library tests: locating the shipped scenes, building small scenes in
// code, and grid / light mesh builds into 64-byte aligned memory that carries a canary tail.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "lmm/grid.h"
#include "lmm/light_mesh.h"
#include "lmm/render.h"
#include "lmm/scene.h"
#include "nff_reader.h"

namespace lmm::test {

/// Repository root: LMM_SOURCE_DIR when set (CTest sets it), else the directory the tests run
/// in (make test runs from the root).
inline std::string source_dir() {
    const char* env = std::getenv("LMM_SOURCE_DIR");
    return env && *env ? std::string(env) : std::string(".");
}

/// Reads demo/scenes/<name>; fails the calling test when the file does not read.
inline bool load_scene(const std::string& name, nff::NffScene* out) {
    nff::NffError err;
    const std::string path = source_dir() + "/demo/scenes/" + name;
    const bool ok = nff::read_nff_file(path, out, &err);
    EXPECT_TRUE(ok) << err.what() << " (set LMM_SOURCE_DIR to the repository root)";
    return ok;
}

/// Byte block aligned to memory_alignment, followed by a canary tail of known bytes so that
/// a test can prove nothing was written past the size the library asked for.
class CanaryBuffer {
public:
    static constexpr size_t tail = 256;
    static constexpr unsigned char canary = 0xA5;
    explicit CanaryBuffer(size_t bytes) : bytes_(bytes), raw_(bytes + tail + memory_alignment) {
        const uintptr_t p = reinterpret_cast<uintptr_t>(raw_.data());
        data_ = raw_.data() + (memory_alignment - p % memory_alignment) % memory_alignment;
        std::memset(data_ + bytes_, canary, tail);
    }
    unsigned char* data() { return data_; }
    size_t size() const { return bytes_; }
    bool tail_intact() const {
        for (size_t k = 0; k < tail; ++k)
            if (data_[bytes_ + k] != canary) return false;
        return true;
    }

private:
    size_t bytes_;
    std::vector<unsigned char> raw_;
    unsigned char* data_;
};

/// A scene assembled in code. desc() is valid until the builder changes.
struct SceneBuilder {
    std::vector<Sphere> spheres;
    std::vector<Triangle> triangles;
    std::vector<Polygon> polygons;
    std::vector<Float3> polygon_vertices;
    std::vector<Box> boxes;
    std::vector<Material> materials;
    std::vector<PointLight> lights;
    Camera camera{{0, 0, 10}, {0, 0, 0}, {0, 1, 0}, 45.0f, 32, 24};
    Float3 background{0, 0, 0};

    uint32_t material(float kd, float ks = 0, float t = 0, float ior = 1, Float3 c = {1, 1, 1},
                      float shine = 10) {
        materials.push_back({c, kd, ks, shine, t, ior});
        return uint32_t(materials.size() - 1);
    }
    void sphere(Float3 c, float r, uint32_t m) { spheres.push_back({c, r, m}); }
    void triangle(Float3 a, Float3 b, Float3 c, uint32_t m) {
        Triangle t{};
        t.v[0] = a, t.v[1] = b, t.v[2] = c;
        t.has_normals = 0;
        t.material = m;
        triangles.push_back(t);
    }
    void polygon(const std::vector<Float3>& v, uint32_t m) {
        polygons.push_back({uint32_t(polygon_vertices.size()), uint32_t(v.size()), m});
        polygon_vertices.insert(polygon_vertices.end(), v.begin(), v.end());
    }
    void box(Float3 lo, Float3 hi, uint32_t m) { boxes.push_back({lo, hi, m}); }
    void light(Float3 p, Float3 i = {1, 1, 1}) { lights.push_back({p, i}); }

    SceneDesc desc() const {
        SceneDesc d;
        d.spheres = spheres.data(), d.sphere_count = uint32_t(spheres.size());
        d.triangles = triangles.data(), d.triangle_count = uint32_t(triangles.size());
        d.polygons = polygons.data(), d.polygon_count = uint32_t(polygons.size());
        d.polygon_vertices = polygon_vertices.data();
        d.polygon_vertex_count = uint32_t(polygon_vertices.size());
        d.boxes = boxes.data(), d.box_count = uint32_t(boxes.size());
        d.materials = materials.data(), d.material_count = uint32_t(materials.size());
        d.lights = lights.data(), d.light_count = uint32_t(lights.size());
        d.camera = camera;
        d.background = background;
        return d;
    }
};

/// A grid built with the size query's exact byte count.
struct BuiltGrid {
    std::vector<unsigned char> raw;
    Grid grid;
};

inline void* align_in(std::vector<unsigned char>& raw, size_t bytes) {
    raw.assign(bytes + memory_alignment, 0);
    const uintptr_t p = reinterpret_cast<uintptr_t>(raw.data());
    return raw.data() + (memory_alignment - p % memory_alignment) % memory_alignment;
}

inline ::testing::AssertionResult build_grid(const SceneDesc& s, Precision prec, BuiltGrid* out) {
    GridParams gp;
    gp.precision = prec;
    size_t bytes = 0;
    Diagnostic d;
    Status st = grid_required_bytes(s, gp, &bytes, &d);
    if (st != Status::ok)
        return ::testing::AssertionFailure() << "grid_required_bytes: " << d.message;
    void* mem = align_in(out->raw, bytes);
    st = grid_build(s, gp, mem, bytes, &out->grid, &d);
    if (st != Status::ok) return ::testing::AssertionFailure() << "grid_build: " << d.message;
    return ::testing::AssertionSuccess();
}

/// A light mesh, laid out and computed over all bricks with the given path.
struct BuiltMesh {
    std::vector<unsigned char> raw;
    LightMesh mesh;
};

inline ::testing::AssertionResult build_mesh(const SceneDesc& s, const Grid& g, float h, float ki,
                                             Path path, BuiltMesh* out, bool seal = true,
                                             bool cull_unseen = false) {
    LightMeshParams lp;
    lp.h = h, lp.ki = ki;
    lp.seal_solids = seal, lp.cull_unseen_sides = cull_unseen;
    size_t bytes = 0;
    Diagnostic d;
    Status st = light_mesh_required_bytes(s, g, lp, &bytes, &d);
    if (st != Status::ok)
        return ::testing::AssertionFailure() << "light_mesh_required_bytes: " << d.message;
    void* mem = align_in(out->raw, bytes);
    st = light_mesh_init(s, g, lp, mem, bytes, &out->mesh, &d);
    if (st != Status::ok) return ::testing::AssertionFailure() << "light_mesh_init: " << d.message;
    st = light_mesh_compute(s, g, out->mesh, path, 0, out->mesh.brick_count, &d);
    if (st != Status::ok)
        return ::testing::AssertionFailure() << "light_mesh_compute: " << d.message;
    return ::testing::AssertionSuccess();
}

/// A bad scene is refused by scene_validate with `want` and a message that contains `names`
/// (the element at fault), and the grid's size query and build, which validate first, give
/// the same Status.
inline void expect_scene_refused(const SceneBuilder& sb, Status want, const std::string& names,
                                 const std::string& what) {
    Diagnostic d;
    EXPECT_EQ(scene_validate(sb.desc(), &d), want) << what << ": " << d.message;
    EXPECT_NE(std::string(d.message).find(names), std::string::npos)
        << what << ": message \"" << d.message << "\" does not name \"" << names << "\"";
    CanaryBuffer buf(1 << 20);
    Grid g;
    size_t n = 0;
    Diagnostic d2;
    EXPECT_EQ(grid_required_bytes(sb.desc(), GridParams{}, &n, nullptr), want) << what;
    EXPECT_EQ(grid_build(sb.desc(), GridParams{}, buf.data(), buf.size(), &g, &d2), want)
        << what;
}

}  // namespace lmm::test
