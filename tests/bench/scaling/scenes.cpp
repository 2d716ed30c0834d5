#include "scenes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bench_util.h"
#include "glm_convert.h"

namespace lmm::bench::scaling {
namespace {

// The top of fig1's floor box is the plane y = 0 over [-6, 6] x [-5, 5].
constexpr double floor_x = 6.0, floor_z = 5.0;

/// Uniform in [0, 1) from the engine's raw 32-bit output: std::mt19937's sequence is fixed by
/// the standard, the standard distributions are not, and the scenes must not change with the
/// C++ library.
double unit(std::mt19937& rng) { return double(rng() >> 8) * (1.0 / 16777216.0); }

struct Box3 {
    glm::dvec3 lo{std::numeric_limits<double>::max()}, hi{-std::numeric_limits<double>::max()};
    void add(const glm::dvec3& p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
};

Box3 scene_bounds(const nff::NffScene& s) {
    Box3 b;
    for (const Sphere& sp : s.spheres) {
        const glm::dvec3 c = to_dvec3(sp.centre);
        b.add(c - glm::dvec3(sp.radius));
        b.add(c + glm::dvec3(sp.radius));
    }
    for (const Triangle& t : s.triangles)
        for (const Float3& v : t.v) b.add(to_dvec3(v));
    for (const Float3& v : s.polygon_vertices) b.add(to_dvec3(v));
    for (const Box& bx : s.boxes) {
        b.add(to_dvec3(bx.min));
        b.add(to_dvec3(bx.max));
    }
    return b;
}

/// fig1 without its spheres: the floor box, its material, the light, camera and background.
nff::NffScene floor_only(const nff::NffScene& fig1) {
    nff::NffScene s;
    s.polygons = fig1.polygons;
    s.polygon_vertices = fig1.polygon_vertices;
    s.materials = fig1.materials;
    s.lights = fig1.lights;
    s.camera = fig1.camera;
    s.background = fig1.background;
    s.hither = fig1.hither;
    return s;
}

/// Three matt, slightly glossy colours for the crowd (fig1's opaque sphere finish).
uint32_t add_crowd_materials(nff::NffScene* s) {
    const uint32_t first = uint32_t(s->materials.size());
    const Float3 colours[3] = {{0.9f, 0.3f, 0.2f}, {0.3f, 0.7f, 0.3f}, {0.3f, 0.4f, 0.9f}};
    for (const Float3& c : colours) s->materials.push_back({c, 0.7f, 0.1f, 20.0f, 0.0f, 1.0f});
    return first;
}

void add_spheres(nff::NffScene* s, uint32_t count, uint64_t seed, double* typical) {
    const uint32_t mat = add_crowd_materials(s);
    std::mt19937 rng(uint32_t(seed ^ (seed >> 32)));
    // Footprints pi r^2 summed over the spheres = a quarter of the floor; radius factor f is
    // uniform in [0.5, 1.5], so E[f^2] = (1.5^3 - 0.5^3) / 3 = 13/12.
    const double area = 4 * floor_x * floor_z;
    const double base = std::sqrt(0.25 * area / (glm::pi<double>() * count * (13.0 / 12.0)));
    for (uint32_t i = 0; i < count; ++i) {
        const double r = base * (0.5 + unit(rng));
        // Centres keep the whole sphere over the floor.
        const double x = (2 * unit(rng) - 1) * std::max(0.0, floor_x - r);
        const double z = (2 * unit(rng) - 1) * std::max(0.0, floor_z - r);
        s->spheres.push_back({to_float3({x, r, z}), float(r), mat + i % 3});
    }
    if (typical) *typical = base;
}

void add_height_field(nff::NffScene* s, uint32_t count, uint64_t seed, double* typical) {
    const uint32_t mat = add_crowd_materials(s);
    std::mt19937 rng(uint32_t(seed ^ (seed >> 32)));
    // Cells shaped like the floor: gx / gz = floor_x / floor_z, 2 gx gz ~ count.
    const uint32_t gz = std::max(1u, uint32_t(std::lround(std::sqrt(count * floor_z / (2 * floor_x)))));
    const uint32_t gx = std::max(1u, uint32_t(std::lround(count / (2.0 * gz))));
    struct Wave {
        double kx, kz, phase;
    };
    Wave waves[3];
    const double two_pi = glm::two_pi<double>();
    for (int w = 0; w < 3; ++w) {
        const double angle = two_pi * unit(rng), wavelength = 3.0 + 3.0 * unit(rng);
        waves[w] = {two_pi / wavelength * std::cos(angle), two_pi / wavelength * std::sin(angle),
                    two_pi * unit(rng)};
    }
    // Slightly inside the floor's edges, 0.05 .. 1.0 above it (never touching it).
    const double x0 = -floor_x + 0.1, z0 = -floor_z + 0.1;
    const double dx = 2 * (floor_x - 0.1) / gx, dz = 2 * (floor_z - 0.1) / gz;
    auto height = [&](double x, double z) {
        double v = 0;
        for (const Wave& w : waves) v += std::sin(w.kx * x + w.kz * z + w.phase);
        return 0.05 + 0.95 * (v + 3.0) / 6.0;
    };
    auto vertex = [&](uint32_t i, uint32_t k) {
        const double x = x0 + dx * i, z = z0 + dz * k;
        return to_float3({x, height(x, z), z});
    };
    for (uint32_t k = 0; k < gz; ++k)
        for (uint32_t i = 0; i < gx; ++i) {
            const Float3 a = vertex(i, k), b = vertex(i + 1, k), c = vertex(i + 1, k + 1),
                         d = vertex(i, k + 1);
            const uint32_t m = mat + (i / 4 + k / 4) % 3;  // patches of colour, not confetti
            Triangle t1{}, t2{};
            t1.v[0] = a, t1.v[1] = d, t1.v[2] = c, t1.material = m;
            t2.v[0] = a, t2.v[1] = c, t2.v[2] = b, t2.material = m;
            s->triangles.push_back(t1);
            s->triangles.push_back(t2);
        }
    if (typical) *typical = dx;
}

}  // namespace

void ring_above(nff::NffScene* s, int n, double radius, double height) {
    nff::NffScene geometry = *s;
    geometry.lights.clear();
    const Box3 b = scene_bounds(geometry);
    const glm::dvec3 up = glm::normalize(to_dvec3(s->camera.up));
    s->lights.resize(1);
    s->lights[0].position = to_float3(0.5 * (b.lo + b.hi) + height * up);
    ring_lights(s, n, radius);
}

nff::NffScene crowd_scene(const nff::NffScene& fig1, Crowd kind, uint32_t count, uint64_t seed,
                          double* typical_size) {
    nff::NffScene s = floor_only(fig1);
    if (kind == Crowd::spheres)
        add_spheres(&s, count, seed, typical_size);
    else
        add_height_field(&s, count, seed, typical_size);
    return s;
}

uint32_t crowd_count(const nff::NffScene& s, Crowd kind) {
    return uint32_t(kind == Crowd::spheres ? s.spheres.size() : s.triangles.size());
}

std::vector<Camera> orbit(const Camera& c, int count) {
    const glm::dvec3 at = to_dvec3(c.at), from = to_dvec3(c.from);
    const glm::dvec3 up = glm::normalize(to_dvec3(c.up));
    std::vector<Camera> out;
    for (int i = 0; i < count; ++i) {
        const glm::dquat turn = glm::angleAxis(double(i) * glm::two_pi<double>() / count, up);
        Camera k = c;
        if (i > 0) k.from = to_float3(at + turn * (from - at));
        out.push_back(k);
    }
    return out;
}

}  // namespace lmm::bench::scaling
