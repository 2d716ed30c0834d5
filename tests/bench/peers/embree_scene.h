// An Embree 3 copy of an lmm scene, for the peer benchmark only (the library never sees Embree).
//
// Conversion (the same geometry lmm renders, up to float rounding):
// - spheres, either of two ways (SphereMode; the benchmark reports the faster):
//   builtin: Embree's analytic sphere primitive (RTC_GEOMETRY_TYPE_SPHERE_POINT; the occlusion
//   filter sees the entry and the exit hit, so a shadow ray through a semitransparent sphere
//   picks up T twice, as SPEC 2 says);
//   user: opaque spheres as user geometry with an exact ray-sphere test (lmm's formula) and a
//   bounds callback for the BVH; transmitting spheres stay built-in (see embree_scene.cpp);
// - triangles: as they are, with their vertex normals for smooth shading;
// - polygons: ear clipping in the polygon's plane (exact for the concave SPD gear faces), every
//   triangle wound like the polygon so that its normal is the polygon's Newell normal;
// - boxes: 12 triangles, wound outwards (NFF has none; kept for completeness);
// - NFF cones: already triangles (the NFF reader tessellates them for lmm too).
// Primitives with T > 0 go into geometries of their own that carry an occlusion filter
// multiplying the shadow ray's transmittance by T and rejecting the hit, so shadow rays through
// semitransparent surfaces cost Embree its filter calls and opaque ones none.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/vec3.hpp>

#include "lmm/scene.h"

namespace lmm::peers {

struct SphereRec {
    glm::vec3 centre;
    float radius;
    uint32_t material;
};

struct TriangleRec {
    glm::vec3 v0, e1, e2;  // v1 = v0 + e1, v2 = v0 + e2; geometric normal along e1 x e2
    glm::vec3 normals[3];
    bool smooth;
    uint32_t material;
};

enum class GeomKind { spheres, triangles };

/// What one Embree geometry holds: its primitives (primID -> index into spheres or triangles)
/// and, for transmitting geometries, each primitive's T for the occlusion filter.
struct GeomInfo {
    GeomKind kind = GeomKind::triangles;
    bool transmits = false;
    std::vector<uint32_t> index;
    std::vector<float> t;
    std::vector<SphereRec> spheres;  // user-geometry spheres, by primID
};

enum class SphereMode { builtin, user };

/// Intersection context of every rtcOccluded call: the occlusion filter of transmitting
/// geometries multiplies transmittance[ray.id] by T (ray.id = the ray's lane or sample slot).
struct ShadowContext {
    RTCIntersectContext base;  // first member: Embree passes &base to the filter
    float* transmittance;
};

class EmbreeScene {
public:
    EmbreeScene() = default;
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;
    ~EmbreeScene();

    /// Converts and commits the scene (BVH build time in build_ms). false + *error.
    bool build(const SceneDesc& scene, std::string* error,
               SphereMode sphere_mode = SphereMode::builtin);

    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<SphereRec> spheres;
    std::vector<TriangleRec> triangles;
    std::vector<GeomInfo> geoms;  // by geomID
    uint32_t triangles_from_polygons = 0, triangles_from_boxes = 0;
    float spawn_offset = 0;  // lmm's value: 2^7 float epsilons of the scene's extent
    double build_ms = 0;
    bool native_ray16 = false;  // this Embree build traces 16-wide packets natively
};

/// Triangulates a simple planar polygon (convex or not) by ear clipping in its plane; appends
/// vertex index triples (into v) wound like the polygon. false when no ear is found (a
/// self-intersecting polygon); collinear vertices are clipped without a triangle.
bool triangulate_polygon(const std::vector<glm::dvec3>& v, std::vector<uint32_t>* tris);

}  // namespace lmm::peers
