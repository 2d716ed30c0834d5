// Reader for Eric Haines' Neutral File Format (NFF), the format of the Standard Procedural
// Databases (SPD), into the library's POD scene arrays (SPEC section 1).
//
// Statements, one per line (`#` lines and blank lines are skipped anywhere):
//   v                      view block; the next six lines are, in this order,
//     from x y z / at x y z / up x y z / angle deg / hither h / resolution w h
//   b r g b                background colour
//   l x y z [r g b]        point light; without a colour it gets sqrt(nL) / (2 nL) per channel,
//                          nL = number of lights in the file (the SPD rule), applied at the end
//   f r g b Kd Ks Shine T ior   material; every primitive after it uses it
//   s cx cy cz r           sphere
//   p n    + n lines x y z            polygon: 3 vertices give a Triangle, more a Polygon whose
//                                     vertices are kept as they are (the library's inside test
//                                     is exact for concave polygons)
//   pp n   + n lines x y z nx ny nz   polygon with vertex normals: 3 vertices give a Triangle,
//                                     more are triangulated by ear clipping in the polygon's
//                                     plane (correct for concave polygons), so n - 2 Triangles
//                                     with the vertex normals; collinear or repeated vertices
//                                     are clipped without emitting their zero-area triangle
//   c      + line bx by bz br + line ax ay az ar
//                          open cone or cylinder from base to apex, no end caps. The library has
//                          no cone primitive, so it is tessellated into 32 segments around the
//                          axis, two Triangles per segment with the smooth vertex normals of the
//                          cone surface, wound outwards. An end of radius 0 (a pointed cone)
//                          gives one Triangle per segment there, since the second would have
//                          zero area: 64 triangles per cylinder or frustum, 32 per pointed cone.
// Numbers may use any C floating-point syntax (strtod); NaN and Inf are rejected, and so is
// anything the library cannot represent (counts beyond 32-bit indices). Zero-radius spheres and
// zero-area polygons are passed through: the library's scene_validate reports them.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "lmm/scene.h"

namespace lmm::nff {

/// Where and why reading failed. `line` is 1-based; errors about the whole file (empty, no
/// view block, no primitives, file ends inside a statement) report its last line (1 for an
/// empty file), and line 0 means no line is at fault (file cannot be opened, out of memory).
struct NffError {
    std::string file;
    int line = 0;
    std::string message;
    /// "file:line: message"
    std::string what() const;
};

/// Tessellation of an NFF `c` primitive (see the header comment).
constexpr uint32_t cone_segments = 32;

/// Upper bounds the reader enforces. The defaults are what the library's 32-bit indices hold;
/// tests lower them to reach the overflow paths without gigabytes of input.
struct NffLimits {
    uint32_t max_polygon_vertices = 1000000;  // per `p`/`pp` statement
    uint32_t max_materials = UINT32_MAX;      // Material indices are uint32_t
    uint32_t max_primitives = UINT32_MAX;     // per primitive array (spheres, triangles, ...)
    uint32_t max_polygon_vertex_total = UINT32_MAX;  // Polygon::first is uint32_t
};

struct NffScene {
    std::vector<lmm::Sphere> spheres;
    std::vector<lmm::Triangle> triangles;
    std::vector<lmm::Polygon> polygons;
    std::vector<lmm::Float3> polygon_vertices;
    std::vector<lmm::Box> boxes;  // NFF has no boxes; kept so callers can add some
    std::vector<lmm::Material> materials;
    std::vector<lmm::PointLight> lights;
    lmm::Camera camera{};
    lmm::Float3 background{0, 0, 0};
    float hither = 0;
    uint32_t cones_tessellated = 0;  // count of `c` primitives turned into triangles

    /// A view of the arrays above; valid until they change.
    lmm::SceneDesc desc() const;
};

/// Reads an NFF file. On failure returns false, leaves `*out` unchanged and fills `*err`
/// (when not null). Never throws.
bool read_nff_file(const std::string& path, NffScene* out, NffError* err);
bool read_nff_file(const std::string& path, NffScene* out, NffError* err, const NffLimits& limits);

/// Reads NFF text; `name` is the file name reported in errors.
bool read_nff_text(const std::string& text, const std::string& name, NffScene* out, NffError* err);
bool read_nff_text(const std::string& text, const std::string& name, NffScene* out, NffError* err,
                   const NffLimits& limits);

}  // namespace lmm::nff
