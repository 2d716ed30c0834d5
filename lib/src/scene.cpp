// scene_validate: every number of the scene model checked once, before anything is built.
#include <cmath>

#include "diag.h"
#include "lmm/scene.h"
#include "scene_check.h"

namespace lmm {
using detail::fail;
using detail::finite;
using detail::finite3;

namespace {

Status check_material(const SceneDesc& s, uint32_t m, const char* what, uint32_t i,
                      Diagnostic* diag) {
    if (m >= s.material_count)
        return fail(diag, Status::invalid_argument, "%s %u: material %u of %u", what, i, m,
                    s.material_count);
    return Status::ok;
}

bool zero_area(const Float3& a, const Float3& b, const Float3& c) {
    const double ux = double(b.x) - double(a.x), uy = double(b.y) - double(a.y), uz = double(b.z) - double(a.z);
    const double vx = double(c.x) - double(a.x), vy = double(c.y) - double(a.y), vz = double(c.z) - double(a.z);
    const double nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    return nx * nx + ny * ny + nz * nz == 0.0;
}

}  // namespace

namespace detail {

Status validate_materials(const SceneDesc& s, Diagnostic* diag) {
    if (s.material_count && !s.materials)
        return fail(diag, Status::invalid_argument, "scene: an array with a count is null");
    for (uint32_t i = 0; i < s.material_count; ++i) {
        const Material& m = s.materials[i];
        if (!finite3(m.colour) || !finite(m.kd) || !finite(m.ks) || !finite(m.shine) ||
            !finite(m.t) || !finite(m.ior))
            return fail(diag, Status::invalid_argument, "material %u: not a finite number", i);
        // The SPD writes ior 0 for opaque materials: ior matters only where T > 0.
        if (m.kd < 0 || m.ks < 0 || m.shine < 0 || m.t < 0 || m.t > 1 || (m.t > 0 && !(m.ior > 0)))
            return fail(diag, Status::invalid_argument,
                        "material %u: needs kd, ks, shine >= 0, 0 <= T <= 1, ior > 0 where T > 0",
                        i);
    }
    return Status::ok;
}

Status validate_lights(const SceneDesc& s, Diagnostic* diag) {
    if (s.light_count && !s.lights)
        return fail(diag, Status::invalid_argument, "scene: an array with a count is null");
    for (uint32_t i = 0; i < s.light_count; ++i)
        if (!finite3(s.lights[i].position) || !finite3(s.lights[i].intensity))
            return fail(diag, Status::invalid_argument, "light %u: not a finite number", i);
    return Status::ok;
}

/// Background and camera.
Status validate_view(const SceneDesc& s, Diagnostic* diag) {
    if (!finite3(s.background))
        return fail(diag, Status::invalid_argument, "background: not a finite number");
    const Camera& c = s.camera;
    if (!finite3(c.from) || !finite3(c.at) || !finite3(c.up) || !finite(c.angle_deg))
        return fail(diag, Status::invalid_argument, "camera: not a finite number");
    if (!(c.angle_deg > 0 && c.angle_deg < 180))
        return fail(diag, Status::invalid_argument, "camera: angle %g not in (0, 180)",
                    double(c.angle_deg));
    if (c.width < 1 || c.height < 2 || c.width > 65536 || c.height > 65536)
        return fail(diag, Status::invalid_argument,
                    "camera: resolution %ux%u (width 1..65536, height 2..65536)", c.width,
                    c.height);
    const double fx = double(c.at.x) - double(c.from.x), fy = double(c.at.y) - double(c.from.y),
                 fz = double(c.at.z) - double(c.from.z);
    const double ux = c.up.x, uy = c.up.y, uz = c.up.z;
    const double rx = fy * uz - fz * uy, ry = fz * ux - fx * uz, rz = fx * uy - fy * ux;
    if (fx * fx + fy * fy + fz * fz == 0.0 || rx * rx + ry * ry + rz * rz == 0.0)
        return fail(diag, Status::invalid_argument,
                    "camera: from equals at, or up is parallel to the view direction");
    return Status::ok;
}

Status validate_shading(const SceneDesc& s, Diagnostic* diag) {
    if (Status st = validate_materials(s, diag); st != Status::ok) return st;
    if (Status st = validate_lights(s, diag); st != Status::ok) return st;
    return validate_view(s, diag);
}

}  // namespace detail

Status scene_validate(const SceneDesc& s, Diagnostic* diag) {
    if ((s.sphere_count && !s.spheres) || (s.triangle_count && !s.triangles) ||
        (s.polygon_count && !s.polygons) || (s.box_count && !s.boxes) ||
        (s.material_count && !s.materials) || (s.light_count && !s.lights) ||
        (s.polygon_vertex_count && !s.polygon_vertices))
        return fail(diag, Status::invalid_argument, "scene: an array with a count is null");
    const uint64_t prims = uint64_t(s.sphere_count) + s.triangle_count + s.polygon_count +
                           s.box_count;
    if (prims == 0) return fail(diag, Status::degenerate_scene, "scene: no primitives");
    if (prims >= (1u << 24))
        return fail(diag, Status::out_of_range, "scene: %llu primitives, at most 16777215",
                    static_cast<unsigned long long>(prims));
    if (Status st = detail::validate_materials(s, diag); st != Status::ok) return st;
    for (uint32_t i = 0; i < s.sphere_count; ++i) {
        const Sphere& p = s.spheres[i];
        if (!finite3(p.centre) || !finite(p.radius))
            return fail(diag, Status::invalid_argument, "sphere %u: not a finite number", i);
        if (!(p.radius > 0))
            return fail(diag, Status::degenerate_scene, "sphere %u: radius %g is not positive",
                        i, double(p.radius));
        if (Status st = check_material(s, p.material, "sphere", i, diag); st != Status::ok)
            return st;
    }
    for (uint32_t i = 0; i < s.triangle_count; ++i) {
        const Triangle& p = s.triangles[i];
        for (int k = 0; k < 3; ++k)
            if (!finite3(p.v[k]) || (p.has_normals && !finite3(p.normals[k])))
                return fail(diag, Status::invalid_argument, "triangle %u: not a finite number",
                            i);
        if (zero_area(p.v[0], p.v[1], p.v[2]))
            return fail(diag, Status::degenerate_scene, "triangle %u: zero area", i);
        if (Status st = check_material(s, p.material, "triangle", i, diag); st != Status::ok)
            return st;
    }
    for (uint32_t i = 0; i < s.polygon_vertex_count; ++i)
        if (!finite3(s.polygon_vertices[i]))
            return fail(diag, Status::invalid_argument, "polygon vertex %u: not a finite number",
                        i);
    for (uint32_t i = 0; i < s.polygon_count; ++i) {
        const Polygon& p = s.polygons[i];
        if (p.count < 3)
            return fail(diag, Status::degenerate_scene, "polygon %u: %u vertices, needs 3", i,
                        p.count);
        if (uint64_t(p.first) + p.count > s.polygon_vertex_count)
            return fail(diag, Status::invalid_argument,
                        "polygon %u: vertices %u..%u beyond the %u given", i, p.first,
                        p.first + p.count - 1, s.polygon_vertex_count);
        bool area = false;
        const Float3* v = s.polygon_vertices + p.first;
        for (uint32_t k = 2; k < p.count && !area; ++k) area = !zero_area(v[0], v[k - 1], v[k]);
        if (!area) return fail(diag, Status::degenerate_scene, "polygon %u: zero area", i);
        if (Status st = check_material(s, p.material, "polygon", i, diag); st != Status::ok)
            return st;
    }
    for (uint32_t i = 0; i < s.box_count; ++i) {
        const Box& b = s.boxes[i];
        if (!finite3(b.min) || !finite3(b.max))
            return fail(diag, Status::invalid_argument, "box %u: not a finite number", i);
        if (!(b.min.x < b.max.x && b.min.y < b.max.y && b.min.z < b.max.z))
            return fail(diag, Status::degenerate_scene, "box %u: min is not below max", i);
        if (Status st = check_material(s, b.material, "box", i, diag); st != Status::ok)
            return st;
    }
    if (Status st = detail::validate_lights(s, diag); st != Status::ok) return st;
    return detail::validate_view(s, diag);
}

}  // namespace lmm
