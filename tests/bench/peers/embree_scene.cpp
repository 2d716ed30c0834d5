#include "embree_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <glm/glm.hpp>

namespace lmm::peers {
namespace {

glm::dvec3 dv(const Float3& f) { return {f.x, f.y, f.z}; }
glm::vec3 fv(const Float3& f) { return {f.x, f.y, f.z}; }

/// Occlusion filter of transmitting geometries: the hit passes light with factor T, so it is
/// multiplied into the ray's transmittance and rejected (traversal goes on to further hits).
void transmit_filter(const RTCFilterFunctionNArguments* args) {
    const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
    auto* cx = reinterpret_cast<ShadowContext*>(args->context);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        cx->transmittance[RTCRayN_id(args->ray, args->N, i)] *= info->t[prim];
        args->valid[i] = 0;
    }
}

// User-geometry spheres: roots of |o + t d - c| = r (d of any length), as lmm solves them
// (the discriminant as r^2 - |oc - b d|^2, no cancellation for distant spheres).
bool sphere_roots(const SphereRec& q, const glm::vec3& o, const glm::vec3& d, float* t0,
                  float* t1) {
    const float dd = glm::dot(d, d);
    const glm::vec3 oc = o - q.centre;
    const float b = glm::dot(oc, d) / dd;
    const glm::vec3 v = oc - d * b;
    const float disc = (q.radius * q.radius - glm::dot(v, v)) / dd;
    if (disc < 0) return false;
    const float sq = std::sqrt(disc);
    *t0 = -b - sq, *t1 = -b + sq;
    return true;
}

void sphere_bounds(const RTCBoundsFunctionArguments* args) {
    const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
    const SphereRec& q = info->spheres[args->primID];
    RTCBounds* b = args->bounds_o;
    b->lower_x = q.centre.x - q.radius, b->lower_y = q.centre.y - q.radius;
    b->lower_z = q.centre.z - q.radius;
    b->upper_x = q.centre.x + q.radius, b->upper_y = q.centre.y + q.radius;
    b->upper_z = q.centre.z + q.radius;
}

glm::vec3 lane_origin(RTCRayN* ray, unsigned N, unsigned i) {
    return {RTCRayN_org_x(ray, N, i), RTCRayN_org_y(ray, N, i), RTCRayN_org_z(ray, N, i)};
}

glm::vec3 lane_direction(RTCRayN* ray, unsigned N, unsigned i) {
    return {RTCRayN_dir_x(ray, N, i), RTCRayN_dir_y(ray, N, i), RTCRayN_dir_z(ray, N, i)};
}

void sphere_intersect(const RTCIntersectFunctionNArguments* args) {
    const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
    const SphereRec& q = info->spheres[args->primID];
    RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, args->N);
    RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, args->N);
    const unsigned N = args->N;
    for (unsigned i = 0; i < N; ++i) {
        if (args->valid[i] != -1) continue;
        const glm::vec3 o = lane_origin(ray, N, i), d = lane_direction(ray, N, i);
        float t0, t1;
        if (!sphere_roots(q, o, d, &t0, &t1)) continue;
        const float lo = RTCRayN_tnear(ray, N, i), hi = RTCRayN_tfar(ray, N, i);
        const float t = t0 > lo && t0 < hi ? t0 : (t1 > lo && t1 < hi ? t1 : -1.0f);
        if (t < 0) continue;
        const glm::vec3 n = o + d * t - q.centre;
        RTCRayN_tfar(ray, N, i) = t;
        RTCHitN_Ng_x(hit, N, i) = n.x, RTCHitN_Ng_y(hit, N, i) = n.y;
        RTCHitN_Ng_z(hit, N, i) = n.z;
        RTCHitN_u(hit, N, i) = 0, RTCHitN_v(hit, N, i) = 0;
        RTCHitN_primID(hit, N, i) = args->primID;
        RTCHitN_geomID(hit, N, i) = args->geomID;
        RTCHitN_instID(hit, N, i, 0) = args->context->instID[0];
    }
}

void sphere_occluded(const RTCOccludedFunctionNArguments* args) {
    const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
    const SphereRec& q = info->spheres[args->primID];
    const unsigned N = args->N;
    for (unsigned i = 0; i < N; ++i) {
        if (args->valid[i] != -1) continue;
        RTCRayN* ray = args->ray;
        const glm::vec3 o = lane_origin(ray, N, i), d = lane_direction(ray, N, i);
        float t0, t1;
        if (!sphere_roots(q, o, d, &t0, &t1)) continue;
        const float lo = RTCRayN_tnear(ray, N, i), hi = RTCRayN_tfar(ray, N, i);
        if ((t0 > lo && t0 < hi) || (t1 > lo && t1 < hi))
            RTCRayN_tfar(ray, N, i) = -INFINITY;  // opaque: occluded
    }
}

glm::dvec3 newell(const std::vector<glm::dvec3>& v) {
    glm::dvec3 n(0);
    for (size_t i = 0; i < v.size(); ++i) {
        const glm::dvec3& a = v[i];
        const glm::dvec3& b = v[(i + 1) % v.size()];
        n += glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x),
                        (a.x - b.x) * (a.y + b.y));
    }
    return n;
}

double cross2(const glm::dvec2& a, const glm::dvec2& b) { return a.x * b.y - a.y * b.x; }

}  // namespace

bool triangulate_polygon(const std::vector<glm::dvec3>& v, std::vector<uint32_t>* tris) {
    const glm::dvec3 n = newell(v);
    // Project onto the plane of the two axes other than the normal's largest; the sign makes
    // the projected polygon counter-clockwise.
    const int drop = std::fabs(n.x) >= std::fabs(n.y) && std::fabs(n.x) >= std::fabs(n.z) ? 0
                     : std::fabs(n.y) >= std::fabs(n.z)                                  ? 1
                                                                                         : 2;
    const double sign = n[drop] < 0 ? -1.0 : 1.0;
    const int ax = (drop + 1) % 3, ay = (drop + 2) % 3;
    std::vector<glm::dvec2> p;
    for (const glm::dvec3& q : v) p.push_back({q[ax], sign * q[ay]});
    std::vector<uint32_t> ring(v.size());
    for (size_t i = 0; i < v.size(); ++i) ring[i] = uint32_t(i);
    double scale = 0;
    for (const glm::dvec2& q : p) scale = std::max({scale, std::fabs(q.x), std::fabs(q.y)});
    const double flat = 1e-12 * scale * scale;  // twice the area below which a corner is flat
    while (ring.size() > 3) {
        bool clipped = false;
        for (size_t k = 0; k < ring.size() && !clipped; ++k) {
            const size_t kp = (k + ring.size() - 1) % ring.size(), kn = (k + 1) % ring.size();
            const glm::dvec2 a = p[ring[kp]], b = p[ring[k]], c = p[ring[kn]];
            const double turn = cross2(b - a, c - b);
            if (std::fabs(turn) <= flat) {  // collinear or repeated: drop without a triangle
                ring.erase(ring.begin() + long(k));
                clipped = true;
                break;
            }
            if (turn < 0) continue;  // reflex corner
            bool empty = true;
            for (size_t j = 0; j < ring.size() && empty; ++j) {
                if (j == k || j == kp || j == kn) continue;
                const glm::dvec2 q = p[ring[j]];
                if (q == a || q == b || q == c) continue;
                empty = !(cross2(b - a, q - a) >= 0 && cross2(c - b, q - b) >= 0 &&
                          cross2(a - c, q - c) >= 0);
            }
            if (!empty) continue;
            tris->insert(tris->end(), {ring[kp], ring[k], ring[kn]});
            ring.erase(ring.begin() + long(k));
            clipped = true;
        }
        if (!clipped) return false;
    }
    const glm::dvec2 a = p[ring[0]], b = p[ring[1]], c = p[ring[2]];
    if (std::fabs(cross2(b - a, c - b)) > flat) tris->insert(tris->end(), {ring[0], ring[1], ring[2]});
    return true;
}

EmbreeScene::~EmbreeScene() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
}

bool EmbreeScene::build(const SceneDesc& s, std::string* error, SphereMode sphere_mode) {
    spheres.clear(), triangles.clear(), geoms.clear();
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    auto grow = [&](const glm::dvec3& p, double r) {
        lo = glm::min(lo, p - r), hi = glm::max(hi, p + r);
    };
    auto add_triangle = [&](const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c,
                            const Float3* normals, uint32_t material) {
        TriangleRec t;
        t.v0 = glm::vec3(a), t.e1 = glm::vec3(b - a), t.e2 = glm::vec3(c - a);
        t.smooth = normals != nullptr;
        for (int k = 0; k < 3; ++k)
            t.normals[k] = normals ? fv(normals[k]) : glm::vec3(0);
        t.material = material;
        triangles.push_back(t);
        grow(a, 0), grow(b, 0), grow(c, 0);
    };
    for (uint32_t i = 0; i < s.sphere_count; ++i) {
        const Sphere& q = s.spheres[i];
        spheres.push_back({fv(q.centre), q.radius, q.material});
        grow(dv(q.centre), q.radius);
    }
    for (uint32_t i = 0; i < s.triangle_count; ++i) {
        const Triangle& q = s.triangles[i];
        add_triangle(dv(q.v[0]), dv(q.v[1]), dv(q.v[2]), q.has_normals ? q.normals : nullptr,
                     q.material);
    }
    const size_t before_polygons = triangles.size();
    for (uint32_t i = 0; i < s.polygon_count; ++i) {
        const Polygon& q = s.polygons[i];
        std::vector<glm::dvec3> v;
        for (uint32_t k = 0; k < q.count; ++k) v.push_back(dv(s.polygon_vertices[q.first + k]));
        std::vector<uint32_t> idx;
        if (!triangulate_polygon(v, &idx))
            return *error = "polygon " + std::to_string(i) + ": no ear found (self-intersecting?)",
                   false;
        for (size_t k = 0; k < idx.size(); k += 3)
            add_triangle(v[idx[k]], v[idx[k + 1]], v[idx[k + 2]], nullptr, q.material);
    }
    triangles_from_polygons = uint32_t(triangles.size() - before_polygons);
    for (uint32_t i = 0; i < s.box_count; ++i) {
        const Box& b = s.boxes[i];
        const glm::dvec3 l = dv(b.min), h = dv(b.max);
        auto corner = [&](int m) {
            return glm::dvec3(m & 1 ? h.x : l.x, m & 2 ? h.y : l.y, m & 4 ? h.z : l.z);
        };
        // Faces as corner quads wound counter-clockwise seen from outside.
        const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                 {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
        for (const auto& f : faces) {
            add_triangle(corner(f[0]), corner(f[1]), corner(f[2]), nullptr, b.material);
            add_triangle(corner(f[0]), corner(f[2]), corner(f[3]), nullptr, b.material);
        }
        triangles_from_boxes += 12;
    }
    // lmm's spawn offset (lib/src/geom/grid_data.h): 2^7 float epsilons of the extent, the
    // larger of the bounding-box diagonal and the largest coordinate magnitude.
    const glm::dvec3 far = glm::max(glm::abs(lo), glm::abs(hi));
    const double extent = std::max({glm::length(hi - lo), far.x, far.y, far.z});
    spawn_offset = float(128.0 * 1.1920928955078125e-7 * extent);

    const auto t0 = std::chrono::steady_clock::now();
    device = rtcNewDevice(nullptr);
    if (!device) return *error = "rtcNewDevice failed", false;
    native_ray16 = rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) != 0;
    scene = rtcNewScene(device);
    // Four geometries at most: opaque and transmitting spheres, opaque and transmitting
    // triangles.
    for (int kind = 0; kind < 2; ++kind)
        for (int transmits = 0; transmits < 2; ++transmits) {
            GeomInfo info;
            info.kind = kind == 0 ? GeomKind::spheres : GeomKind::triangles;
            info.transmits = transmits != 0;
            const size_t n = kind == 0 ? spheres.size() : triangles.size();
            for (size_t i = 0; i < n; ++i) {
                const uint32_t m = kind == 0 ? spheres[i].material : triangles[i].material;
                const float t = s.materials[m].t;
                if ((t > 0) != info.transmits) continue;
                info.index.push_back(uint32_t(i));
                info.t.push_back(t);
            }
            if (info.index.empty()) continue;
            geoms.push_back(std::move(info));
        }
    for (unsigned id = 0; id < geoms.size(); ++id) {
        GeomInfo& info = geoms[id];
        const size_t n = info.index.size();
        RTCGeometry g;
        // Transmitting spheres stay built-in in both modes: as user geometry, the occluded
        // callback multiplied T into some 16-wide shadow rays more often than they cross the
        // sphere (fig5: 2403 wrong pixels in packet mode; single rays were right), so Embree
        // may call it more than once per ray and primitive.
        const bool user = info.kind == GeomKind::spheres && sphere_mode == SphereMode::user &&
                          !info.transmits;
        if (user) {
            for (size_t k = 0; k < n; ++k) info.spheres.push_back(spheres[info.index[k]]);
            g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
            rtcSetGeometryUserPrimitiveCount(g, unsigned(n));
            rtcSetGeometryUserData(g, &info);
            rtcSetGeometryBoundsFunction(g, sphere_bounds, &info);
            rtcSetGeometryIntersectFunction(g, sphere_intersect);
            rtcSetGeometryOccludedFunction(g, sphere_occluded);
        } else if (info.kind == GeomKind::spheres) {
            g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
                g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), n));
            for (size_t k = 0; k < n; ++k) {
                const SphereRec& q = spheres[info.index[k]];
                v[4 * k] = q.centre.x, v[4 * k + 1] = q.centre.y, v[4 * k + 2] = q.centre.z;
                v[4 * k + 3] = q.radius;
            }
        } else {
            g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
            auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
                g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 3 * n));
            auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
                g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
            for (size_t k = 0; k < n; ++k) {
                const TriangleRec& q = triangles[info.index[k]];
                const glm::vec3 p[3] = {q.v0, q.v0 + q.e1, q.v0 + q.e2};
                for (int c = 0; c < 3; ++c) {
                    v[9 * k + 3 * size_t(c)] = p[c].x;
                    v[9 * k + 3 * size_t(c) + 1] = p[c].y;
                    v[9 * k + 3 * size_t(c) + 2] = p[c].z;
                    ix[3 * k + size_t(c)] = unsigned(3 * k + size_t(c));
                }
            }
        }
        if (info.transmits) {
            rtcSetGeometryUserData(g, &info);
            rtcSetGeometryOccludedFilterFunction(g, transmit_filter);
        }
        rtcCommitGeometry(g);
        rtcAttachGeometryByID(scene, g, id);
        rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene);
    build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                   .count();
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE)
        return *error = "Embree reported an error while building the scene", false;
    return true;
}

}  // namespace lmm::peers
