// NFF reader: a line-by-line parser that checks every number and count before it touches the
// scene, so any malformed file ends in an NffError rather than a crash or a half-read scene.
#include "nff_reader.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>
#include <sstream>
#include <string_view>
#include <utility>

#include <glm/glm.hpp>

#include "glm_convert.h"

namespace lmm::nff {

std::string NffError::what() const {
    return file + ":" + std::to_string(line) + ": " + message;
}

SceneDesc NffScene::desc() const {
    SceneDesc d;
    d.spheres = spheres.data();
    d.sphere_count = static_cast<uint32_t>(spheres.size());
    d.triangles = triangles.data();
    d.triangle_count = static_cast<uint32_t>(triangles.size());
    d.polygons = polygons.data();
    d.polygon_count = static_cast<uint32_t>(polygons.size());
    d.polygon_vertices = polygon_vertices.data();
    d.polygon_vertex_count = static_cast<uint32_t>(polygon_vertices.size());
    d.boxes = boxes.data();
    d.box_count = static_cast<uint32_t>(boxes.size());
    d.materials = materials.data();
    d.material_count = static_cast<uint32_t>(materials.size());
    d.lights = lights.data();
    d.light_count = static_cast<uint32_t>(lights.size());
    d.camera = camera;
    d.background = background;
    return d;
}

namespace {

// Largest accepted image side: far beyond any figure, small enough that w * h * 3 floats
// cannot overflow a size_t on 32-bit hosts.
constexpr long max_resolution = 16384;

// The z component of the 3D cross product of (a, 0) and (b, 0).
double perp_dot(glm::dvec2 a, glm::dvec2 b) {
    return a.x * b.y - a.y * b.x;
}

// Twice the signed area of the triangle o, a, b: positive when it turns counter-clockwise.
double cross2(glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
    return perp_dot(a - o, b - o);
}

// v / |v|. Not glm::normalize, which multiplies by inversesqrt(dot(v, v)) and so rounds
// differently from a division by the length.
glm::dvec3 unit(glm::dvec3 v) {
    return v / glm::length(v);
}

bool point_in_or_on_triangle(glm::dvec2 q, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c,
                             double orient) {
    return orient * cross2(a, b, q) >= 0 && orient * cross2(b, c, q) >= 0 &&
           orient * cross2(c, a, q) >= 0;
}

// NUL is deliberately not white space: it stays inside a token, which then fails to parse.
bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

// Ear clipping of a simple polygon given in 2D. Returns vertex index triples in the polygon's
// own winding. A vertex is an ear when it is strictly convex and no other remaining vertex lies
// in or on its triangle (vertices equal to a corner are skipped, as they are the same point).
// Collinear or repeated vertices are removed without a triangle, since the library rejects
// zero-area triangles. A polygon of zero total area is fanned as it is, so the library's
// validation reports it like any other zero-area polygon. If no ear exists (a self-intersecting
// polygon) the most convex vertex is clipped anyway, so the loop always ends.
std::vector<std::array<uint32_t, 3>> ear_clip(const std::vector<glm::dvec2>& p) {
    std::vector<std::array<uint32_t, 3>> out;
    const uint32_t n = static_cast<uint32_t>(p.size());
    double area2 = 0;
    for (uint32_t i = 0; i < n; ++i) area2 += perp_dot(p[i], p[(i + 1) % n]);
    if (area2 == 0) {
        for (uint32_t i = 1; i + 1 < n; ++i) out.push_back({0, i, i + 1});
        return out;
    }
    const double orient = area2 > 0 ? 1.0 : -1.0;
    std::vector<uint32_t> ring(n);
    for (uint32_t i = 0; i < n; ++i) ring[i] = i;

    size_t start = 0;
    while (ring.size() > 3) {
        const size_t m = ring.size();
        bool clipped = false;
        size_t degenerate = m, best = 0;
        double best_cross = -std::numeric_limits<double>::infinity();
        for (size_t k = 0; k < m && !clipped; ++k) {
            const size_t i = (start + k) % m;
            const uint32_t ia = ring[(i + m - 1) % m], ib = ring[i], ic = ring[(i + 1) % m];
            const double c = orient * cross2(p[ia], p[ib], p[ic]);
            if (c == 0 && degenerate == m) degenerate = i;
            if (c > best_cross) {
                best_cross = c;
                best = i;
            }
            if (c <= 0) continue;
            bool blocked = false;
            for (size_t j = 0; j < m && !blocked; ++j) {
                const glm::dvec2 q = p[ring[j]];
                if (q == p[ia] || q == p[ib] || q == p[ic]) continue;
                blocked = point_in_or_on_triangle(q, p[ia], p[ib], p[ic], orient);
            }
            if (blocked) continue;
            out.push_back({ia, ib, ic});
            ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(i));
            start = i;
            clipped = true;
        }
        if (clipped) continue;
        if (degenerate != m) {
            ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(degenerate));
            start = degenerate;
            continue;
        }
        out.push_back({ring[(best + m - 1) % m], ring[best], ring[(best + 1) % m]});
        ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(best));
        start = best;
    }
    if (orient * cross2(p[ring[0]], p[ring[1]], p[ring[2]]) != 0 || out.empty()) {
        out.push_back({ring[0], ring[1], ring[2]});
    }
    return out;
}

struct Line {
    int number = 0;
    std::vector<std::string_view> tokens;
};

class Parser {
  public:
    Parser(const std::string& text, const std::string& name, const NffLimits& limits)
        : text_(text), limits_(limits) {
        error_.file = name;
    }

    bool run(NffScene* scene);
    const NffError& error() const { return error_; }

  private:
    bool next_line(Line* line);
    bool fail(int line, const std::string& message);
    bool fail_at_end(const std::string& message) { return fail(std::max(last_line_, 1), message); }

    bool expect_numbers(const Line& l, size_t count, const char* what);
    bool number(const Line& l, size_t index, float* out);
    bool numbers(const Line& l, size_t first, size_t count, float* out);
    bool integer(const Line& l, size_t index, long* out);
    bool room_for(size_t used, uint32_t limit, int line, const char* what);
    bool need_material(const Line& l);

    bool read_view(const Line& v);
    bool read_keyword_line(const char* keyword, size_t count, float* out, Line* l);
    bool read_light(const Line& l);
    bool read_material(const Line& l);
    bool read_sphere(const Line& l);
    bool read_polygon(const Line& l, bool with_normals);
    bool read_cone(const Line& l);

    const std::string& text_;
    NffLimits limits_;
    NffError error_;
    NffScene scene_;
    std::vector<bool> light_has_colour_;
    size_t pos_ = 0;
    int line_number_ = 0;
    int last_line_ = 0;
    bool have_view_ = false;
    bool have_statement_ = false;
};

bool Parser::fail(int line, const std::string& message) {
    error_.line = line;
    error_.message = message;
    return false;
}

// Advances to the next line with a statement, skipping blank and `#` lines. `\r` counts as
// white space so files with DOS line ends read the same.
bool Parser::next_line(Line* line) {
    while (pos_ < text_.size()) {
        size_t end = text_.find('\n', pos_);
        if (end == std::string::npos) end = text_.size();
        const std::string_view s(text_.data() + pos_, end - pos_);
        pos_ = end + 1;
        ++line_number_;
        last_line_ = line_number_;
        line->number = line_number_;
        line->tokens.clear();
        size_t i = 0;
        while (i < s.size()) {
            while (i < s.size() && is_space(s[i])) ++i;
            const size_t b = i;
            while (i < s.size() && !is_space(s[i])) ++i;
            if (i > b) line->tokens.push_back(s.substr(b, i - b));
        }
        if (line->tokens.empty() || line->tokens[0][0] == '#') continue;
        have_statement_ = true;
        return true;
    }
    return false;
}

bool Parser::expect_numbers(const Line& l, size_t count, const char* what) {
    const size_t found = l.tokens.size() - 1;
    if (found < count) {
        return fail(l.number, "truncated line: " + std::string(what) + " needs " +
                                  std::to_string(count) + " numbers, found " +
                                  std::to_string(found));
    }
    if (found > count) {
        return fail(l.number, "extra tokens: " + std::string(what) + " takes " +
                                  std::to_string(count) + " numbers, found " +
                                  std::to_string(found));
    }
    return true;
}

bool Parser::number(const Line& l, size_t index, float* out) {
    const std::string tok(l.tokens[index]);
    errno = 0;
    char* end = nullptr;
    const double d = std::strtod(tok.c_str(), &end);
    if (tok.empty() || end != tok.c_str() + tok.size()) {
        return fail(l.number, "'" + tok + "' is not a number");
    }
    if (std::isnan(d)) return fail(l.number, "'" + tok + "' is NaN");
    // Values beyond the float range would become Inf in the scene arrays.
    if (std::isinf(d) || std::fabs(d) > static_cast<double>(std::numeric_limits<float>::max())) {
        return fail(l.number, "'" + tok + "' is Inf or out of float range");
    }
    *out = static_cast<float>(d);
    return true;
}

bool Parser::numbers(const Line& l, size_t first, size_t count, float* out) {
    for (size_t i = 0; i < count; ++i) {
        if (!number(l, first + i, &out[i])) return false;
    }
    return true;
}

bool Parser::integer(const Line& l, size_t index, long* out) {
    const std::string tok(l.tokens[index]);
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(tok.c_str(), &end, 10);
    if (tok.empty() || end != tok.c_str() + tok.size()) {
        return fail(l.number, "'" + tok + "' is not an integer");
    }
    // Saturated values are simply huge; the range checks of the caller reject them.
    *out = (errno == ERANGE)
               ? (v < 0 ? std::numeric_limits<long>::min() : std::numeric_limits<long>::max())
               : v;
    return true;
}

bool Parser::room_for(size_t used, uint32_t limit, int line, const char* what) {
    if (used < limit) return true;
    return fail(line, std::string(what) + " index overflow: more than " + std::to_string(limit) +
                          " " + what + "s");
}

bool Parser::need_material(const Line& l) {
    if (!scene_.materials.empty()) return true;
    return fail(l.number, "primitive '" + std::string(l.tokens[0]) + "' before any 'f' material");
}

// Reads one line of the view block, which must start with `keyword` followed by `count` numbers.
bool Parser::read_keyword_line(const char* keyword, size_t count, float* out, Line* l) {
    if (!next_line(l)) {
        return fail_at_end(std::string("file ends inside the 'v' block (expected '") + keyword +
                           "')");
    }
    if (l->tokens[0] != keyword) {
        return fail(l->number, std::string("expected '") + keyword + "' in the 'v' block, found '" +
                                   std::string(l->tokens[0]) + "'");
    }
    return expect_numbers(*l, count, keyword) && (out == nullptr || numbers(*l, 1, count, out));
}

bool Parser::read_view(const Line& v) {
    if (have_view_) return fail(v.number, "second 'v' block");
    if (!expect_numbers(v, 0, "'v'")) return false;
    have_view_ = true;
    Camera& cam = scene_.camera;
    Line l;
    float from[3], at[3], up[3], angle, hither;
    if (!read_keyword_line("from", 3, from, &l) || !read_keyword_line("at", 3, at, &l) ||
        !read_keyword_line("up", 3, up, &l)) {
        return false;
    }
    if (!read_keyword_line("angle", 1, &angle, &l)) return false;
    if (!(angle > 0 && angle < 180)) {
        return fail(l.number, "angle " + std::string(l.tokens[1]) + " is not in (0, 180) degrees");
    }
    if (!read_keyword_line("hither", 1, &hither, &l)) return false;
    if (!read_keyword_line("resolution", 2, nullptr, &l)) return false;
    long w = 0, h = 0;
    if (!integer(l, 1, &w) || !integer(l, 2, &h)) return false;
    if (w < 1 || w > max_resolution || h < 1 || h > max_resolution) {
        return fail(l.number, "resolution " + std::string(l.tokens[1]) + " x " +
                                  std::string(l.tokens[2]) + " is not in 1..16384");
    }
    cam.from = {from[0], from[1], from[2]};
    cam.at = {at[0], at[1], at[2]};
    cam.up = {up[0], up[1], up[2]};
    cam.angle_deg = angle;
    cam.width = static_cast<uint32_t>(w);
    cam.height = static_cast<uint32_t>(h);
    scene_.hither = hither;
    return true;
}

bool Parser::read_light(const Line& l) {
    const size_t found = l.tokens.size() - 1;
    // `l x y z` or `l x y z r g b`: 4 or 5 numbers are a colour cut short.
    if (found > 3 && found < 6) {
        return fail(l.number, "truncated line: 'l' colour needs 3 numbers, found " +
                                  std::to_string(found - 3));
    }
    if (!expect_numbers(l, found >= 6 ? 6 : 3, "'l'")) return false;
    float v[6] = {0, 0, 0, 0, 0, 0};
    if (!numbers(l, 1, found, v)) return false;
    if (!room_for(scene_.lights.size(), limits_.max_primitives, l.number, "light")) return false;
    scene_.lights.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}});
    light_has_colour_.push_back(found == 6);
    return true;
}

bool Parser::read_material(const Line& l) {
    float v[8];
    if (!expect_numbers(l, 8, "'f'") || !numbers(l, 1, 8, v)) return false;
    if (!room_for(scene_.materials.size(), limits_.max_materials, l.number, "material")) {
        return false;
    }
    scene_.materials.push_back({{v[0], v[1], v[2]}, v[3], v[4], v[5], v[6], v[7]});
    return true;
}

bool Parser::read_sphere(const Line& l) {
    float v[4];
    if (!need_material(l) || !expect_numbers(l, 4, "'s'") || !numbers(l, 1, 4, v)) return false;
    if (v[3] < 0) return fail(l.number, "negative sphere radius " + std::string(l.tokens[4]));
    if (!room_for(scene_.spheres.size(), limits_.max_primitives, l.number, "sphere")) return false;
    scene_.spheres.push_back(
        {{v[0], v[1], v[2]}, v[3], static_cast<uint32_t>(scene_.materials.size() - 1)});
    return true;
}

bool Parser::read_polygon(const Line& head, bool with_normals) {
    const char* what = with_normals ? "'pp'" : "'p'";
    long n = 0;
    if (!need_material(head) || !expect_numbers(head, 1, what) || !integer(head, 1, &n)) {
        return false;
    }
    if (n < 0) return fail(head.number, "negative polygon vertex count " + std::to_string(n));
    if (n < 3) {
        return fail(head.number, "polygon with fewer than 3 vertices (" + std::to_string(n) + ")");
    }
    if (n > static_cast<long>(limits_.max_polygon_vertices)) {
        return fail(head.number, "absurd polygon vertex count " + std::string(head.tokens[1]) +
                                     " (limit " + std::to_string(limits_.max_polygon_vertices) +
                                     ")");
    }
    const size_t count = static_cast<size_t>(n);
    const size_t per_vertex = with_normals ? 6 : 3;
    std::vector<Float3> pos(count), nor(with_normals ? count : 0);
    Line l;
    for (size_t i = 0; i < count; ++i) {
        if (!next_line(&l)) {
            return fail_at_end("file ends inside the polygon of line " +
                               std::to_string(head.number) + " (" + std::to_string(i) + " of " +
                               std::to_string(count) + " vertices read)");
        }
        // A vertex line has no keyword, so all its tokens are numbers.
        const size_t found = l.tokens.size();
        if (found != per_vertex) {
            return fail(l.number,
                        std::string(found < per_vertex ? "truncated line" : "extra tokens") +
                            ": polygon vertex takes " + std::to_string(per_vertex) +
                            " numbers, found " + std::to_string(found));
        }
        float v[6];
        for (size_t k = 0; k < per_vertex; ++k) {
            if (!number(l, k, &v[k])) return false;
        }
        pos[i] = {v[0], v[1], v[2]};
        if (with_normals) nor[i] = {v[3], v[4], v[5]};
    }

    const uint32_t material = static_cast<uint32_t>(scene_.materials.size() - 1);
    auto add_triangle = [&](uint32_t a, uint32_t b, uint32_t c) {
        Triangle t{};
        t.v[0] = pos[a];
        t.v[1] = pos[b];
        t.v[2] = pos[c];
        if (with_normals) {
            t.normals[0] = nor[a];
            t.normals[1] = nor[b];
            t.normals[2] = nor[c];
        }
        t.has_normals = with_normals ? 1 : 0;
        t.material = material;
        scene_.triangles.push_back(t);
    };
    if (count == 3) {
        if (!room_for(scene_.triangles.size(), limits_.max_primitives, head.number, "triangle")) {
            return false;
        }
        add_triangle(0, 1, 2);
        return true;
    }
    if (!with_normals) {
        if (!room_for(scene_.polygons.size(), limits_.max_primitives, head.number, "polygon")) {
            return false;
        }
        const size_t first = scene_.polygon_vertices.size();
        if (first + count > limits_.max_polygon_vertex_total) {
            return fail(head.number, "polygon vertex index overflow: more than " +
                                         std::to_string(limits_.max_polygon_vertex_total) +
                                         " polygon vertices in the file");
        }
        scene_.polygon_vertices.insert(scene_.polygon_vertices.end(), pos.begin(), pos.end());
        scene_.polygons.push_back(
            {static_cast<uint32_t>(first), static_cast<uint32_t>(count), material});
        return true;
    }

    // Project onto the coordinate plane most parallel to the polygon (largest component of
    // Newell's normal), which keeps the 2D polygon simple whenever the 3D one is.
    glm::dvec3 normal(0);
    for (size_t i = 0; i < count; ++i) {
        const glm::dvec3 a = to_dvec3(pos[i]), b = to_dvec3(pos[(i + 1) % count]);
        const glm::dvec3 d = a - b, s = a + b;
        normal += glm::dvec3(d.y * s.z, d.z * s.x, d.x * s.y);
    }
    const glm::dvec3 m = glm::abs(normal);
    std::vector<glm::dvec2> flat(count);
    for (size_t i = 0; i < count; ++i) {
        const glm::dvec3 q = to_dvec3(pos[i]);
        if (m.z >= m.x && m.z >= m.y)
            flat[i] = {q.x, q.y};
        else if (m.y >= m.x)
            flat[i] = {q.z, q.x};
        else
            flat[i] = {q.y, q.z};
    }
    const auto tris = ear_clip(flat);
    if (scene_.triangles.size() + tris.size() > limits_.max_primitives) {
        return fail(head.number, "triangle index overflow: more than " +
                                     std::to_string(limits_.max_primitives) + " triangles");
    }
    for (const auto& t : tris) add_triangle(t[0], t[1], t[2]);
    return true;
}

bool Parser::read_cone(const Line& head) {
    if (!need_material(head) || !expect_numbers(head, 0, "'c'")) return false;
    float v[2][4];
    Line l;
    for (int k = 0; k < 2; ++k) {
        if (!next_line(&l)) {
            return fail_at_end("file ends inside the cone of line " + std::to_string(head.number));
        }
        if (l.tokens.size() != 4) {
            return fail(l.number,
                        std::string(l.tokens.size() < 4 ? "truncated line" : "extra tokens") +
                            ": cone end takes 4 numbers, found " + std::to_string(l.tokens.size()));
        }
        for (size_t i = 0; i < 4; ++i) {
            if (!number(l, i, &v[k][i])) return false;
        }
        if (v[k][3] < 0) return fail(l.number, "negative cone radius " + std::string(l.tokens[3]));
    }
    // Centres and radii of the base and apex ends.
    const glm::dvec3 bc(v[0][0], v[0][1], v[0][2]), tc(v[1][0], v[1][1], v[1][2]);
    const double br = v[0][3], tr = v[1][3];
    const double len = glm::length(tc - bc);
    if (!(len > 0)) return fail(head.number, "cone with base and apex at the same point");
    const glm::dvec3 a = (tc - bc) / len;
    // u is any unit vector perpendicular to the axis: x (or y when the axis is close to x) minus
    // its component along the axis. w = a x u completes a right-handed frame, so increasing
    // theta winds counter-clockwise seen from the apex. The picked vector lies in the xy plane,
    // so only xy enter the dot product and u.z is -pd * a.z.
    const glm::dvec2 pick = std::fabs(a.x) < 0.9 ? glm::dvec2(1, 0) : glm::dvec2(0, 1);
    const double pd = glm::dot(pick, glm::dvec2(a));
    const glm::dvec3 u = unit(glm::dvec3(pick - pd * glm::dvec2(a), -pd * a.z));
    const glm::dvec3 w = glm::cross(a, u);
    // The surface normal leans towards the narrow end by the slope of the radius along the axis.
    const double lean = (br - tr) / len;

    const uint32_t per_segment = (br > 0 ? 1u : 0u) + (tr > 0 ? 1u : 0u);
    if (per_segment == 0) return fail(head.number, "cone with both radii zero");
    if (scene_.triangles.size() + size_t(cone_segments) * per_segment > limits_.max_primitives) {
        return fail(head.number, "triangle index overflow: more than " +
                                     std::to_string(limits_.max_primitives) + " triangles");
    }
    const uint32_t material = static_cast<uint32_t>(scene_.materials.size() - 1);
    const double two_pi = 6.283185307179586476925286766559;
    std::vector<Float3> base(cone_segments + 1), apex(cone_segments + 1), normal(cone_segments + 1);
    for (uint32_t i = 0; i <= cone_segments; ++i) {
        // The last ring point repeats the first exactly, so the seam has no crack.
        const double theta = two_pi * double(i % cone_segments) / cone_segments;
        const double c = std::cos(theta), s = std::sin(theta);
        const glm::dvec3 r = c * u + s * w;  // unit radial direction
        base[i] = to_float3(bc + br * r);
        apex[i] = to_float3(tc + tr * r);
        normal[i] = to_float3(unit(r + lean * a));
    }
    auto add = [&](Float3 p0, Float3 n0, Float3 p1, Float3 n1, Float3 p2, Float3 n2) {
        Triangle t{};
        t.v[0] = p0;
        t.v[1] = p1;
        t.v[2] = p2;
        t.normals[0] = n0;
        t.normals[1] = n1;
        t.normals[2] = n2;
        t.has_normals = 1;
        t.material = material;
        scene_.triangles.push_back(t);
    };
    for (uint32_t i = 0; i < cone_segments; ++i) {
        const uint32_t j = i + 1;
        if (br > 0) add(base[i], normal[i], base[j], normal[j], apex[j], normal[j]);
        if (tr > 0) add(base[i], normal[i], apex[j], normal[j], apex[i], normal[i]);
    }
    ++scene_.cones_tessellated;
    return true;
}

bool Parser::run(NffScene* scene) {
    Line l;
    while (next_line(&l)) {
        const std::string_view k = l.tokens[0];
        bool ok = false;
        if (k == "v") {
            ok = read_view(l);
        } else if (k == "b") {
            float c[3];
            ok = expect_numbers(l, 3, "'b'") && numbers(l, 1, 3, c);
            if (ok) scene_.background = {c[0], c[1], c[2]};
        } else if (k == "l") {
            ok = read_light(l);
        } else if (k == "f") {
            ok = read_material(l);
        } else if (k == "s") {
            ok = read_sphere(l);
        } else if (k == "p" || k == "pp") {
            ok = read_polygon(l, k == "pp");
        } else if (k == "c") {
            ok = read_cone(l);
        } else {
            ok = fail(l.number, "unknown keyword '" + std::string(k) + "'");
        }
        if (!ok) return false;
    }
    if (!have_statement_) return fail_at_end("empty file: no NFF statements");
    if (!have_view_) return fail_at_end("missing 'v' view block");
    if (scene_.spheres.empty() && scene_.triangles.empty() && scene_.polygons.empty()) {
        return fail_at_end("no primitives in the file");
    }
    if (!scene_.lights.empty()) {
        const double nl = double(scene_.lights.size());
        const float spd = static_cast<float>(std::sqrt(nl) / (2 * nl));
        for (size_t i = 0; i < scene_.lights.size(); ++i) {
            if (!light_has_colour_[i]) scene_.lights[i].intensity = {spd, spd, spd};
        }
    }
    *scene = std::move(scene_);
    return true;
}

void set_error(NffError* err, const std::string& file, int line, const std::string& message) {
    if (err == nullptr) return;
    err->file = file;
    err->line = line;
    err->message = message;
}

}  // namespace

bool read_nff_text(const std::string& text, const std::string& name, NffScene* out, NffError* err,
                   const NffLimits& limits) {
    if (out == nullptr) {
        set_error(err, name, 0, "no output scene given");
        return false;
    }
    // Allocation is the only thing here that can throw; a file too big for memory is an error.
    try {
        Parser parser(text, name, limits);
        NffScene scene;
        if (!parser.run(&scene)) {
            if (err != nullptr) *err = parser.error();
            return false;
        }
        *out = std::move(scene);
        return true;
    } catch (const std::bad_alloc&) {
        set_error(err, name, 0, "out of memory");
    } catch (...) {
        set_error(err, name, 0, "unexpected internal error");
    }
    return false;
}

bool read_nff_text(const std::string& text, const std::string& name, NffScene* out, NffError* err) {
    return read_nff_text(text, name, out, err, NffLimits{});
}

bool read_nff_file(const std::string& path, NffScene* out, NffError* err, const NffLimits& limits) {
    std::string text;
    try {
        std::ifstream in(path, std::ios::binary);
        if (!in) {
            set_error(err, path, 0, std::string("cannot open file: ") + std::strerror(errno));
            return false;
        }
        std::ostringstream buf;
        buf << in.rdbuf();
        if (in.bad()) {
            set_error(err, path, 0, "cannot read file");
            return false;
        }
        text = std::move(buf).str();
    } catch (...) {
        set_error(err, path, 0, "cannot read file (out of memory)");
        return false;
    }
    return read_nff_text(text, path, out, err, limits);
}

bool read_nff_file(const std::string& path, NffScene* out, NffError* err) {
    return read_nff_file(path, out, err, NffLimits{});
}

}  // namespace lmm::nff
