// The scene model of SPEC section 1, as plain structs over caller-owned arrays.
// Coordinates are float: the reference path widens them to double, the fast path uses them as
// they are, so both paths render exactly the same geometry. The library copies nothing out of
// these arrays except into the acceleration grid it is given memory for.
#pragma once
#include <cstdint>

#include "lmm/status.h"

namespace lmm {

struct Float3 {
    float x, y, z;
};

/// NFF `f` line: colour, diffuse Kd, specular Ks, Phong exponent, transmission T, index of
/// refraction against the empty space around the surface.
struct Material {
    Float3 colour;
    float kd, ks, shine, t, ior;
};

struct Sphere {
    Float3 centre;
    float radius;
    uint32_t material;
};

/// Triangle; `normals` are the vertex normals for smooth shading when `has_normals` != 0.
struct Triangle {
    Float3 v[3];
    Float3 normals[3];
    uint32_t has_normals;
    uint32_t material;
};

/// Planar polygon, possibly concave (inside test by crossing number, exact for any simple
/// polygon). Its vertices are `polygon_vertices[first .. first+count)` of the SceneDesc.
struct Polygon {
    uint32_t first;
    uint32_t count;
    uint32_t material;
};

/// Axis-aligned box, a closed solid.
struct Box {
    Float3 min, max;
    uint32_t material;
};

struct PointLight {
    Float3 position;
    Float3 intensity;  // RGB
};

/// Pinhole camera. `angle_deg` is the vertical field of view between the centres of the top
/// and bottom pixel rows (SPEC section 1).
struct Camera {
    Float3 from, at, up;
    float angle_deg;
    uint32_t width, height;
};

struct SceneDesc {
    const Sphere* spheres = nullptr;
    uint32_t sphere_count = 0;
    const Triangle* triangles = nullptr;
    uint32_t triangle_count = 0;
    const Polygon* polygons = nullptr;
    uint32_t polygon_count = 0;
    const Float3* polygon_vertices = nullptr;
    uint32_t polygon_vertex_count = 0;
    const Box* boxes = nullptr;
    uint32_t box_count = 0;
    const Material* materials = nullptr;
    uint32_t material_count = 0;
    const PointLight* lights = nullptr;
    uint32_t light_count = 0;
    Camera camera = {};
    Float3 background = {0.f, 0.f, 0.f};
};

/// Checks every array and number of the scene (counts, indices, NaN/Inf, negative radii,
/// polygons with fewer than 3 vertices, lights and camera). Returns invalid_argument or
/// degenerate_scene with a message naming the first offending element.
[[nodiscard]] Status scene_validate(const SceneDesc& scene, Diagnostic* diag);

}  // namespace lmm
