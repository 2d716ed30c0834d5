// NFF reader: every rejected input names its line and its problem, valid scenes come out with
// the documented rules (materials, SPD light intensity, ear clipping, cone tessellation), and
// the shipped paper and SPD scenes read with their published counts.
#include "nff_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

namespace lmm::nff {
namespace {

// Seven lines of view block, then a material on line 8: test statements start on line 9.
const std::string view =
    "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 45\nhither 0.1\nresolution 64 48\n";
const std::string material = "f 1 1 1 1 0 0 0 1\n";
const std::string head = view + material;

std::string source_dir() {
    if (const char* env = std::getenv("LMM_SOURCE_DIR")) return env;
    // The Makefile compiles from the repository root, so __FILE__ is usually relative.
    const std::string file = __FILE__;
    const size_t at = file.rfind("tests/unit/");
    if (at == std::string::npos || at == 0) return ".";
    return file.substr(0, at);
}

std::string scene_path(const std::string& name) {
    return source_dir() + "/demo/scenes/" + name;
}

// Reads `text`, expects it to fail on `line` with a message containing `words`.
void expect_error(const std::string& text, int line, const std::string& words,
                  const NffLimits& limits = NffLimits{}) {
    NffScene scene;
    scene.cones_tessellated = 77;  // sentinel: a failed read must not touch the output
    NffError err;
    EXPECT_FALSE(read_nff_text(text, "t.nff", &scene, &err, limits));
    EXPECT_EQ(err.file, "t.nff");
    EXPECT_EQ(err.line, line) << err.what();
    EXPECT_NE(err.message.find(words), std::string::npos)
        << "message \"" << err.message << "\" does not name \"" << words << "\"";
    EXPECT_EQ(scene.cones_tessellated, 77u);
}

NffScene read_ok(const std::string& text) {
    NffScene scene;
    NffError err;
    EXPECT_TRUE(read_nff_text(text, "t.nff", &scene, &err)) << err.what();
    return scene;
}

Float3 sub(Float3 a, Float3 b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
Float3 cross(Float3 a, Float3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
float dot(Float3 a, Float3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
float length(Float3 a) {
    return std::sqrt(dot(a, a));
}
// Twice-area vector of a triangle, along its right-handed normal.
Float3 area2(const Triangle& t) {
    return cross(sub(t.v[1], t.v[0]), sub(t.v[2], t.v[0]));
}

// ---- errors -------------------------------------------------------------------------------

TEST(NffErrors, WhatIsFileLineMessage) {
    NffError e{"a.nff", 12, "boom"};
    EXPECT_EQ(e.what(), "a.nff:12: boom");
}

TEST(NffErrors, EmptyFile) {
    expect_error("", 1, "empty file");
    expect_error("# only a comment\n\n   \n", 3, "empty file");
}

TEST(NffErrors, NoPrimitives) {
    expect_error(head + "l 1 1 1\n", 9, "no primitives");
}

TEST(NffErrors, MissingViewBlock) {
    expect_error(material + "s 0 0 0 1\n", 2, "missing 'v'");
}

TEST(NffErrors, ViewBlockOutOfOrder) {
    expect_error("v\nat 0 0 0\nfrom 0 0 5\n", 2, "expected 'from'");
}

TEST(NffErrors, FileEndsInsideViewBlock) {
    expect_error("v\nfrom 0 0 5\nat 0 0 0\n", 3, "file ends inside the 'v' block");
}

TEST(NffErrors, SecondViewBlock) {
    expect_error(head + view, 9, "second 'v' block");
}

TEST(NffErrors, UnknownKeyword) {
    expect_error(head + "q 1 2 3\n", 9, "unknown keyword 'q'");
}

TEST(NffErrors, PrimitiveBeforeMaterial) {
    expect_error(view + "s 0 0 0 1\n", 8, "before any 'f' material");
}

TEST(NffErrors, TruncatedLine) {
    expect_error(head + "s 0 0 0\n", 9, "truncated line");
    expect_error(head + "f 1 1 1 1 0 0 0\n", 9, "truncated line");
    expect_error(head + "l 1 2 3 1 1\n", 9, "truncated line: 'l' colour");
    expect_error(head + "p 3\n0 0 0\n1 0\n", 11, "truncated line");
    expect_error(head + "pp 3\n0 0 0 0 0 1\n1 0 0\n", 11, "truncated line");
    expect_error(head + "c\n0 0 0 1\n0 0 1\n", 11, "truncated line");
    std::string v = view;
    v.replace(v.find("resolution 64 48"), 16, "resolution 64");
    expect_error(v + material, 7, "truncated line");
}

TEST(NffErrors, ExtraTokens) {
    expect_error(head + "s 0 0 0 1 2\n", 9, "extra tokens");
    expect_error(head + "b 0 0 0 0\n", 9, "extra tokens");
    expect_error(head + "p 3\n0 0 0\n1 0 0 5\n", 11, "extra tokens");
    expect_error("v 1\n", 1, "extra tokens");
}

TEST(NffErrors, NotANumber) {
    expect_error(head + "s 0 0 zero 1\n", 9, "'zero' is not a number");
    expect_error(head + "s 0 0 1.5x 1\n", 9, "'1.5x' is not a number");
    expect_error(head + "p three\n", 9, "'three' is not an integer");
    expect_error(head + "p 3.0\n", 9, "'3.0' is not an integer");
    // A NUL byte is not white space, so it spoils the token instead of ending it.
    expect_error(head + std::string("s 0 0 1\0 1\n", 11), 9, "is not a number");
}

TEST(NffErrors, NanAndInf) {
    expect_error(head + "s 0 0 nan 1\n", 9, "NaN");
    expect_error(head + "s 0 0 0 inf\n", 9, "Inf");
    expect_error(head + "s 0 0 -Infinity 1\n", 9, "Inf");
    expect_error(head + "s 1e39 0 0 1\n", 9, "out of float range");
    expect_error(head + "p 3\n0 0 0\n1 nan 0\n0 1 0\n", 11, "NaN");
}

TEST(NffErrors, NegativeCount) {
    expect_error(head + "p -4\n", 9, "negative polygon vertex count");
    expect_error(head + "pp -1\n", 9, "negative polygon vertex count");
}

TEST(NffErrors, AbsurdCount) {
    expect_error(head + "p 1000001\n", 9, "absurd polygon vertex count");
    expect_error(head + "p 99999999999999999999999\n", 9, "absurd polygon vertex count");
}

TEST(NffErrors, PolygonWithFewerThanThreeVertices) {
    expect_error(head + "p 2\n0 0 0\n1 0 0\n", 9, "polygon with fewer than 3 vertices");
    expect_error(head + "pp 0\n", 9, "polygon with fewer than 3 vertices");
}

TEST(NffErrors, FileEndsInsidePolygon) {
    expect_error(head + "p 4\n0 0 0\n1 0 0\n", 11, "file ends inside the polygon of line 9");
    expect_error(head + "p 4\n0 0 0\n1 0 0\n# comment\n\n", 13, "2 of 4 vertices");
}

TEST(NffErrors, FileEndsInsideCone) {
    expect_error(head + "c\n0 0 0 1\n", 10, "file ends inside the cone");
}

TEST(NffErrors, BadCones) {
    expect_error(head + "c\n0 0 0 -1\n0 0 1 1\n", 10, "negative cone radius");
    expect_error(head + "c\n0 0 0 1\n0 0 0 1\n", 9, "same point");
    expect_error(head + "c\n0 0 0 0\n0 0 1 0\n", 9, "both radii zero");
}

TEST(NffErrors, NegativeSphereRadius) {
    expect_error(head + "s 0 0 0 -0.5\n", 9, "negative sphere radius");
}

TEST(NffErrors, ResolutionOutOfRange) {
    for (const char* bad : {"resolution 0 48", "resolution 64 16385", "resolution -1 -1"}) {
        std::string v = view;
        v.replace(v.find("resolution 64 48"), 16, bad);
        expect_error(v + material + "s 0 0 0 1\n", 7, "is not in 1..16384");
    }
    std::string v = view;
    v.replace(v.find("resolution 64 48"), 16, "resolution 16384 1");
    EXPECT_EQ(read_ok(v + material + "s 0 0 0 1\n").camera.width, 16384u);
}

TEST(NffErrors, AngleOutOfRange) {
    for (const char* bad : {"angle 0", "angle 180", "angle -30", "angle 1e3"}) {
        std::string v = view;
        v.replace(v.find("angle 45"), 8, bad);
        expect_error(v + material + "s 0 0 0 1\n", 5, "not in (0, 180)");
    }
}

TEST(NffErrors, MaterialIndexOverflow) {
    // The default limit is what a uint32_t index holds; a lowered one reaches the same check.
    NffLimits limits;
    limits.max_materials = 2;
    expect_error(head + material + material + "s 0 0 0 1\n", 10, "material index overflow", limits);
}

TEST(NffErrors, PrimitiveAndVertexIndexOverflow) {
    NffLimits limits;
    limits.max_primitives = 1;
    expect_error(head + "s 0 0 0 1\ns 0 0 0 1\n", 10, "sphere index overflow", limits);
    limits = NffLimits{};
    limits.max_polygon_vertex_total = 7;
    const std::string quad = "p 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
    expect_error(head + quad + quad, 14, "polygon vertex index overflow", limits);
}

TEST(NffErrors, FileCannotBeOpened) {
    NffScene scene;
    NffError err;
    EXPECT_FALSE(read_nff_file("/nonexistent-dir/none.nff", &scene, &err));
    EXPECT_EQ(err.file, "/nonexistent-dir/none.nff");
    EXPECT_EQ(err.line, 0);
    EXPECT_NE(err.message.find("cannot open"), std::string::npos) << err.message;
}

TEST(NffErrors, NullOutputAndNullError) {
    EXPECT_FALSE(read_nff_text(head + "s 0 0 0 1\n", "t.nff", nullptr, nullptr));
    NffScene scene;
    EXPECT_FALSE(read_nff_text("junk\n", "t.nff", &scene, nullptr));
}

// Every prefix and many random corruptions of a valid scene either read or fail with a line
// inside the text: the reader must never crash, hang or throw on malformed input.
TEST(NffErrors, CorruptedInputNeverCrashes) {
    const std::string good = head +
                             "l 1 2 3\ns 0 0 0 1\np 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
                             "pp 4\n0 0 0 0 0 1\n2 0 0 0 0 1\n1 1 0 0 0 1\n0 2 0 0 0 1\n"
                             "c\n0 0 0 1\n0 0 1 0.5\n";
    const int lines = static_cast<int>(std::count(good.begin(), good.end(), '\n'));
    for (size_t cut = 0; cut < good.size(); ++cut) {
        NffScene scene;
        NffError err;
        if (!read_nff_text(good.substr(0, cut), "t.nff", &scene, &err)) {
            EXPECT_GE(err.line, 1);
            EXPECT_LE(err.line, lines);
        }
    }
    std::mt19937 rng(12345);
    const std::string alphabet = "0123456789 .-+eE\nspcfl#x\t";
    for (int round = 0; round < 2000; ++round) {
        std::string s = good;
        for (int k = 0; k < 3; ++k) s[rng() % s.size()] = alphabet[rng() % alphabet.size()];
        NffScene scene;
        NffError err;
        if (!read_nff_text(s, "t.nff", &scene, &err)) {
            EXPECT_GE(err.line, 1) << s;
            EXPECT_FALSE(err.message.empty());
        }
    }
}

// ---- valid input --------------------------------------------------------------------------

TEST(NffRead, SceneRoundTrip) {
    const std::string text =
        "# a comment line\n"
        "b 0.1 0.2 0.3\n" +
        view +
        "l 1 2 3\n"
        "l 4 5 6 0.5 0.6 0.7\n"
        "l 7 8 9\n"
        "f 1 0 0 0.5 0.25 10 0 1\n"
        "s 1 2 3 0.5\n"
        "p 3\n0 0 0\n1 0 0\n0 1 0\n"
        "f 0 1 0 0.7 0.3 20 0.6 1.5\n"
        "p 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n"
        "pp 3\n0 0 1 0 0 1\n1 0 1 0 0 1\n0 1 1 0 0 1\n"
        "s 0 0 0 0\n";
    const NffScene s = read_ok(text);
    EXPECT_FLOAT_EQ(s.background.y, 0.2f);
    EXPECT_FLOAT_EQ(s.camera.from.z, 5.0f);
    EXPECT_FLOAT_EQ(s.camera.up.y, 1.0f);
    EXPECT_FLOAT_EQ(s.camera.angle_deg, 45.0f);
    EXPECT_EQ(s.camera.width, 64u);
    EXPECT_EQ(s.camera.height, 48u);
    EXPECT_FLOAT_EQ(s.hither, 0.1f);

    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_FLOAT_EQ(s.materials[1].colour.y, 1.0f);
    EXPECT_FLOAT_EQ(s.materials[1].kd, 0.7f);
    EXPECT_FLOAT_EQ(s.materials[1].ks, 0.3f);
    EXPECT_FLOAT_EQ(s.materials[1].shine, 20.0f);
    EXPECT_FLOAT_EQ(s.materials[1].t, 0.6f);
    EXPECT_FLOAT_EQ(s.materials[1].ior, 1.5f);

    // SPD rule: the two lights without colour share sqrt(3) / (2 * 3); the coloured one keeps it.
    ASSERT_EQ(s.lights.size(), 3u);
    const float spd = std::sqrt(3.0f) / 6.0f;
    EXPECT_FLOAT_EQ(s.lights[0].intensity.x, spd);
    EXPECT_FLOAT_EQ(s.lights[0].intensity.z, spd);
    EXPECT_FLOAT_EQ(s.lights[1].intensity.x, 0.5f);
    EXPECT_FLOAT_EQ(s.lights[1].intensity.z, 0.7f);
    EXPECT_FLOAT_EQ(s.lights[2].intensity.y, spd);
    EXPECT_FLOAT_EQ(s.lights[2].position.z, 9.0f);

    // Each primitive takes the latest material; the zero-radius sphere is passed through.
    ASSERT_EQ(s.spheres.size(), 2u);
    EXPECT_EQ(s.spheres[0].material, 0u);
    EXPECT_FLOAT_EQ(s.spheres[0].radius, 0.5f);
    EXPECT_EQ(s.spheres[1].material, 1u);
    EXPECT_EQ(s.spheres[1].radius, 0.0f);
    ASSERT_EQ(s.triangles.size(), 2u);
    EXPECT_EQ(s.triangles[0].has_normals, 0u);
    EXPECT_EQ(s.triangles[0].material, 0u);
    EXPECT_FLOAT_EQ(s.triangles[0].v[1].x, 1.0f);
    EXPECT_EQ(s.triangles[1].has_normals, 1u);
    EXPECT_EQ(s.triangles[1].material, 1u);
    EXPECT_FLOAT_EQ(s.triangles[1].normals[2].z, 1.0f);
    ASSERT_EQ(s.polygons.size(), 1u);
    EXPECT_EQ(s.polygons[0].first, 0u);
    EXPECT_EQ(s.polygons[0].count, 4u);
    EXPECT_EQ(s.polygons[0].material, 1u);
    ASSERT_EQ(s.polygon_vertices.size(), 4u);
    EXPECT_FLOAT_EQ(s.polygon_vertices[2].y, 1.0f);
    EXPECT_EQ(s.cones_tessellated, 0u);

    const SceneDesc d = s.desc();
    EXPECT_EQ(d.spheres, s.spheres.data());
    EXPECT_EQ(d.sphere_count, 2u);
    EXPECT_EQ(d.triangle_count, 2u);
    EXPECT_EQ(d.polygon_count, 1u);
    EXPECT_EQ(d.polygon_vertices, s.polygon_vertices.data());
    EXPECT_EQ(d.polygon_vertex_count, 4u);
    EXPECT_EQ(d.box_count, 0u);
    EXPECT_EQ(d.material_count, 2u);
    EXPECT_EQ(d.light_count, 3u);
    EXPECT_EQ(d.camera.width, 64u);
    EXPECT_FLOAT_EQ(d.background.z, 0.3f);
}

TEST(NffRead, CSyntaxNumbersTabsAndDosLineEnds) {
    const NffScene s = read_ok(head + "s\t+.5 -2.5e-1 0x1p-2\t5.\r\n# x\r\n\r\n");
    ASSERT_EQ(s.spheres.size(), 1u);
    EXPECT_FLOAT_EQ(s.spheres[0].centre.x, 0.5f);
    EXPECT_FLOAT_EQ(s.spheres[0].centre.y, -0.25f);
    EXPECT_FLOAT_EQ(s.spheres[0].centre.z, 0.25f);
    EXPECT_FLOAT_EQ(s.spheres[0].radius, 5.0f);
}

TEST(NffRead, ZeroAreaPolygonIsPassedThrough) {
    const NffScene s = read_ok(head + "p 4\n0 0 0\n1 0 0\n2 0 0\n3 0 0\n");
    ASSERT_EQ(s.polygons.size(), 1u);
    EXPECT_EQ(s.polygons[0].count, 4u);
}

// An L of area 3 whose vertex (1, 1) is reflex: a fan from vertex 0 would cover the notch.
struct Vertex2 {
    float a, b;
};
const Vertex2 l_shape[6] = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};

void check_l_triangulation(const NffScene& s, Float3 plane_normal, int u_axis, int v_axis) {
    ASSERT_EQ(s.triangles.size(), 4u);  // n - 2
    EXPECT_TRUE(s.polygons.empty());
    double area = 0;
    for (const Triangle& t : s.triangles) {
        EXPECT_EQ(t.has_normals, 1u);
        EXPECT_EQ(t.material, 0u);
        const Float3 n = area2(t);
        // Every triangle keeps the polygon's winding, so none is flipped or overlapping.
        EXPECT_GT(dot(n, plane_normal), 0.0f);
        area += 0.5 * length(n);
        // The centroid must lie in the L, not in the notch [1,2] x [1,2].
        const float* c0 = &t.v[0].x;
        const float* c1 = &t.v[1].x;
        const float* c2 = &t.v[2].x;
        const float cu = (c0[u_axis] + c1[u_axis] + c2[u_axis]) / 3;
        const float cv = (c0[v_axis] + c1[v_axis] + c2[v_axis]) / 3;
        EXPECT_FALSE(cu > 1 && cv > 1) << "triangle in the notch at " << cu << ", " << cv;
        for (const Float3& vn : t.normals) EXPECT_FLOAT_EQ(dot(vn, plane_normal), 1.0f);
    }
    EXPECT_NEAR(area, 3.0, 1e-6);
}

TEST(NffRead, PpConcaveLShapeIsEarClipped) {
    std::string text = head + "pp 6\n";
    for (const Vertex2& p : l_shape) {
        text += std::to_string(p.a) + " " + std::to_string(p.b) + " 2 0 0 1\n";
    }
    check_l_triangulation(read_ok(text), {0, 0, 1}, 0, 1);
}

TEST(NffRead, PpConcaveLShapeClockwiseInTiltedPlane) {
    // The same L in the plane y = 3 as (x, z) = (b, a), listed backwards. Since z x x = +y the
    // forward order would face +y, so this one faces -y.
    std::string text = head + "pp 6\n";
    for (int i = 5; i >= 0; --i) {
        text += std::to_string(l_shape[i].b) + " 3 " + std::to_string(l_shape[i].a) + " 0 -1 0\n";
    }
    check_l_triangulation(read_ok(text), {0, -1, 0}, 2, 0);
}

TEST(NffRead, PpCollinearVertexGivesNoZeroAreaTriangle) {
    const NffScene s =
        read_ok(head + "pp 5\n0 0 0 0 0 1\n1 0 0 0 0 1\n2 0 0 0 0 1\n2 2 0 0 0 1\n0 2 0 0 0 1\n");
    ASSERT_GE(s.triangles.size(), 2u);
    double area = 0;
    for (const Triangle& t : s.triangles) {
        EXPECT_GT(length(area2(t)), 0.0f);
        area += 0.5 * length(area2(t));
    }
    EXPECT_NEAR(area, 4.0, 1e-6);
}

TEST(NffRead, CylinderTessellation) {
    const NffScene s = read_ok(head + "c\n0 0 -1 2\n0 0 3 2\n");
    EXPECT_EQ(s.cones_tessellated, 1u);
    ASSERT_EQ(s.triangles.size(), 2 * cone_segments);
    for (const Triangle& t : s.triangles) {
        EXPECT_EQ(t.has_normals, 1u);
        Float3 centroid{0, 0, 0};
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(std::hypot(t.v[k].x, t.v[k].y), 2.0, 1e-5);
            // A cylinder's normal is radial: unit length, no axial part, along the vertex.
            EXPECT_NEAR(length(t.normals[k]), 1.0, 1e-6);
            EXPECT_NEAR(t.normals[k].z, 0.0, 1e-6);
            EXPECT_NEAR(t.normals[k].x * t.v[k].y - t.normals[k].y * t.v[k].x, 0.0, 1e-5);
            centroid = {centroid.x + t.v[k].x, centroid.y + t.v[k].y, 0};
        }
        EXPECT_GT(dot(area2(t), centroid), 0.0f) << "triangle wound inwards";
    }
}

TEST(NffRead, PointedConeTessellation) {
    // Apex radius 0: one triangle per segment. Radius falls by 1 per unit of height, so the
    // surface normal leans 45 degrees towards the apex.
    const NffScene s = read_ok(head + "c\n1 1 0 1\n1 1 1 0\nc\n0 0 0 1\n0 0 1 0.5\n");
    EXPECT_EQ(s.cones_tessellated, 2u);
    ASSERT_EQ(s.triangles.size(), cone_segments + 2 * cone_segments);
    for (uint32_t i = 0; i < cone_segments; ++i) {
        const Triangle& t = s.triangles[i];
        EXPECT_GT(length(area2(t)), 0.0f);
        for (const Float3& n : t.normals) EXPECT_NEAR(n.z, std::sqrt(0.5), 1e-6);
        const Float3 out = sub(t.v[0], {1, 1, 0});
        EXPECT_GT(dot(area2(t), out), 0.0f) << "triangle wound inwards";
    }
}

TEST(NffRead, PolygonVerticesMayBeInterruptedByComments) {
    const NffScene s = read_ok(head + "p 4\n0 0 0\n# c\n1 0 0\n\n1 1 0\n0 1 0\n");
    ASSERT_EQ(s.polygons.size(), 1u);
    EXPECT_FLOAT_EQ(s.polygon_vertices[3].y, 1.0f);
}

// ---- shipped scenes -----------------------------------------------------------------------

NffScene read_scene(const std::string& name) {
    NffScene s;
    NffError err;
    EXPECT_TRUE(read_nff_file(scene_path(name), &s, &err))
        << err.what() << " (set LMM_SOURCE_DIR to the repository root)";
    return s;
}

void expect_camera(const Camera& c, Float3 from, Float3 at, Float3 up, float angle, uint32_t w,
                   uint32_t h) {
    EXPECT_FLOAT_EQ(c.from.x, from.x);
    EXPECT_FLOAT_EQ(c.from.y, from.y);
    EXPECT_FLOAT_EQ(c.from.z, from.z);
    EXPECT_FLOAT_EQ(c.at.x, at.x);
    EXPECT_FLOAT_EQ(c.at.y, at.y);
    EXPECT_FLOAT_EQ(c.at.z, at.z);
    EXPECT_FLOAT_EQ(c.up.x, up.x);
    EXPECT_FLOAT_EQ(c.up.y, up.y);
    EXPECT_FLOAT_EQ(c.up.z, up.z);
    EXPECT_FLOAT_EQ(c.angle_deg, angle);
    EXPECT_EQ(c.width, w);
    EXPECT_EQ(c.height, h);
}

// Zero-area primitives, which the library's validation would reject.
size_t zero_area_count(const NffScene& s) {
    size_t n = 0;
    for (const Triangle& t : s.triangles) n += length(area2(t)) == 0.0f ? 1 : 0;
    for (const Polygon& p : s.polygons) {
        Float3 sum{0, 0, 0};
        for (uint32_t i = 0; i < p.count; ++i) {
            const Float3 a = s.polygon_vertices[p.first + i];
            const Float3 b = s.polygon_vertices[p.first + (i + 1) % p.count];
            const Float3 c = cross(a, b);
            sum = {sum.x + c.x, sum.y + c.y, sum.z + c.z};
        }
        n += length(sum) == 0.0f ? 1 : 0;
    }
    return n;
}

TEST(NffScenes, PaperFig1) {
    const NffScene s = read_scene("fig1.nff");
    expect_camera(s.camera, {0, 4.5f, 11}, {0, 1.2f, 0}, {0, 1, 0}, 40, 640, 480);
    EXPECT_EQ(s.spheres.size(), 2u);
    EXPECT_EQ(s.polygons.size(), 6u);
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_FLOAT_EQ(s.lights[0].intensity.x, 1.0f);
    EXPECT_FLOAT_EQ(s.hither, 0.01f);
    EXPECT_EQ(zero_area_count(s), 0u);
}

TEST(NffScenes, PaperFig5) {
    const NffScene s = read_scene("fig5.nff");
    expect_camera(s.camera, {0, 4.5f, 11}, {0, 1.2f, 0}, {0, 1, 0}, 40, 640, 480);
    EXPECT_EQ(s.spheres.size(), 3u);
    EXPECT_EQ(s.polygons.size(), 6u);
    EXPECT_EQ(s.lights.size(), 1u);
    EXPECT_EQ(zero_area_count(s), 0u);
}

TEST(NffScenes, SpdBalls) {
    const NffScene s = read_scene("balls.nff");
    expect_camera(s.camera, {2.1f, 1.3f, 1.7f}, {0, 0, 0}, {0, 0, 1}, 45, 512, 512);
    EXPECT_EQ(s.spheres.size(), 7381u);
    EXPECT_EQ(s.polygons.size() + s.triangles.size(), 1u);
    ASSERT_EQ(s.lights.size(), 3u);
    for (const PointLight& l : s.lights) EXPECT_FLOAT_EQ(l.intensity.y, std::sqrt(3.0f) / 6.0f);
    EXPECT_FLOAT_EQ(s.background.z, 0.753f);
    EXPECT_EQ(zero_area_count(s), 0u);
}

TEST(NffScenes, SpdTetra) {
    const NffScene s = read_scene("tetra.nff");
    expect_camera(s.camera, {1.02285f, -3.17715f, -2.17451f}, {-0.004103f, -0.004103f, 0.216539f},
                  {-0.816497f, -0.816497f, 0.816497f}, 45, 512, 512);
    EXPECT_EQ(s.triangles.size(), 4096u);
    EXPECT_TRUE(s.polygons.empty());
    ASSERT_EQ(s.lights.size(), 1u);
    EXPECT_FLOAT_EQ(s.lights[0].intensity.x, 0.5f);
    EXPECT_EQ(zero_area_count(s), 0u);
}

TEST(NffScenes, SpdGears) {
    const NffScene s = read_scene("gears.nff");
    expect_camera(s.camera, {-1.1f, -2.1f, 2.6f}, {0, 0, 0}, {0, 0, 1}, 45, 512, 512);
    EXPECT_EQ(s.polygons.size() + s.triangles.size(), 9345u);
    ASSERT_EQ(s.lights.size(), 5u);
    for (const PointLight& l : s.lights) EXPECT_FLOAT_EQ(l.intensity.z, std::sqrt(5.0f) / 10.0f);
    EXPECT_FLOAT_EQ(s.hither, 1.0f);
    uint32_t max_count = 0;
    for (const Polygon& p : s.polygons) max_count = std::max(max_count, p.count);
    EXPECT_EQ(max_count, 144u);
    EXPECT_EQ(zero_area_count(s), 0u);
}

}  // namespace
}  // namespace lmm::nff
