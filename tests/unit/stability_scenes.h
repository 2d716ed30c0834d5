// The scenes of the stability tests and the lmm-stability report, built in code so that each
// case states its geometry next to the claim it tests. Units: the floor is 12 x 12, the
// default light mesh h = 0.15, kI = 2 (r = 0.3), so "thin" means thinner than 0.15 or 0.3.
#pragma once
#include <string>
#include <vector>

#include "stability_oracle.h"

namespace lmm::stability {

using oracle::Scene;
using oracle::V3;

constexpr float default_h = 0.15f, default_ki = 2.0f;
constexpr uint32_t test_w = 80, test_h = 60;

/// A case: a scene, the light mesh parameters, and what it is about.
struct Case {
    std::string id, title;
    Scene scene;
    float h = default_h, ki = default_ki;
    double wall = -1;  // wall thickness of the room and wall cases
};

inline Scene floor_scene(uint32_t w, uint32_t hgt) {
    Scene s;
    const uint32_t m = s.mat(0.8, {0.9, 0.9, 0.85});
    s.block({-6, 0, -6}, {6, 0, 6}, m);  // a rectangle in y = 0
    s.camera = Camera{{3.5f, 5.0f, 6.5f}, {0, 0.4f, 0}, {0, 1, 0}, 45.0f, w, hgt};
    return s;
}

/// A closed room, inside [-2, 2] x [0, 2] x [-2, 2], walls `t` thick outside it (t = 0:
/// rectangles extended past the corners so that they cross and leave no crack), lights outside
/// (above the ceiling and beside a wall), camera inside. Nothing inside can be lit.
inline Scene closed_room(double t, bool ceiling, uint32_t w, uint32_t hgt) {
    Scene s;
    const uint32_t m = s.mat(0.8, {0.9, 0.85, 0.8});
    const double a = 2, top = 2, e = t > 0 ? t : 0.05;  // rectangles overlap by 0.05
    auto slab = [&](int axis, double at, double outwards) {
        V3 lo{-a - e, -e, -a - e}, hi{a + e, top + e, a + e};
        const double x0 = outwards > 0 ? at : at - t, x1 = outwards > 0 ? at + t : at;
        lo[axis] = x0, hi[axis] = x1;
        s.block(lo, hi, m);
    };
    slab(0, -a, -1), slab(0, a, 1), slab(2, -a, -1), slab(2, a, 1), slab(1, 0, -1);
    if (ceiling) slab(1, top, 1);
    s.light({0.5, 4.0, 0.3});
    s.light({3.5, 1.0, 0.5}, {0.6, 0.6, 0.6});
    s.camera = Camera{{1.3f, 1.5f, 1.6f}, {-1.0f, 0.4f, -1.2f}, {0, 1, 0}, 75.0f, w, hgt};
    return s;
}

/// A wall `t` thick (t = 0: a rectangle) standing on the floor at x = 0, 2 high, spanning the
/// floor; the light on the -x side above the wall's top, so the +x side has a shadow 2.4
/// long and the corners at the wall's foot are concave on both sides.
inline Scene wall_on_floor(double t, uint32_t w, uint32_t hgt) {
    Scene s = floor_scene(w, hgt);
    const uint32_t m = s.mat(0.7, {0.8, 0.4, 0.3});
    s.block({-t / 2, 0, -6}, {t / 2, 2, 6}, m);
    s.light({-3, 4.5, 0.4});
    s.camera = Camera{{2.0f, 4.5f, 6.0f}, {0.3f, 0.6f, 0}, {0, 1, 0}, 50.0f, w, hgt};
    return s;
}

/// A sphere of radius 1 resting on the floor, a smaller sphere and a box closer than r to it
/// (gaps 0.5 r and 0.25 r), light above to the side.
inline Scene sphere_on_floor(uint32_t w, uint32_t hgt, double r = 0.3) {
    Scene s = floor_scene(w, hgt);
    const uint32_t red = s.mat(0.7, {0.8, 0.3, 0.2}), blue = s.mat(0.7, {0.3, 0.4, 0.8});
    s.ball({0, 1, 0}, 1, red);
    s.ball({1.0 + 0.5 * r + 0.6, 0.6, 0}, 0.6, blue);  // 0.5 r from the big sphere
    s.block({-0.6, 0, 1.0 + 0.25 * r}, {0.6, 0.8, 2.2}, blue);  // 0.25 r in front of it
    s.light({-4, 6, 2.5});
    return s;
}

/// Light and camera at grazing angles (2 and 4 degrees above the floor).
inline Scene grazing(uint32_t w, uint32_t hgt) {
    Scene s = sphere_on_floor(w, hgt);
    s.lights.clear();
    s.light({-8, 8 * std::tan(2 * M_PI / 180), 1});
    s.camera = Camera{{6.0f, float(6 * std::tan(4 * M_PI / 180)), 4.0f}, {0, 0, 0}, {0, 1, 0},
                      40.0f, w, hgt};
    return s;
}

/// The light exactly on the top of the big sphere (a point of its surface).
inline Scene light_on_surface(uint32_t w, uint32_t hgt) {
    Scene s = sphere_on_floor(w, hgt);
    s.lights.clear();
    s.light({0, 2, 0});
    s.light({-4, 6, 2.5}, {0.5, 0.5, 0.5});
    return s;
}

/// The light inside a semitransparent sphere (T = 0.6): every point outside sees it through
/// one crossing, V = 0.6.
inline Scene light_in_glass(uint32_t w, uint32_t hgt) {
    Scene s = sphere_on_floor(w, hgt);
    const uint32_t glass = s.mat(0.1, {0.9, 0.9, 1.0}, 0.6, 1.5, 0.1);
    s.ball({-2.5, 3.5, 1.5}, 0.8, glass);
    s.lights.clear();
    s.light({-2.5, 3.5, 1.5});
    return s;
}

/// Every oracle case of the leak and false-darkening tests.
inline std::vector<Case> oracle_cases(uint32_t w, uint32_t hgt) {
    std::vector<Case> v;
    const double h = default_h, r = double(default_h) * double(default_ki);
    const struct {
        const char* id;
        double t;
        const char* what;
    } walls[] = {{"0", 0, "a rectangle (zero thickness)"},
                 {"tiny", 3e-5, "3e-5 thick (below eps and the spawn offset)"},
                 {"quarter_h", 0.25 * h, "h / 4 thick"},
                 {"three_quarter_r", 0.75 * r, "0.75 r thick (between h and r)"},
                 {"two_r", 2 * r, "2 r thick"}};
    for (const auto& wl : walls)
        v.push_back({std::string("room_") + wl.id,
                     std::string("closed room, walls ") + wl.what, closed_room(wl.t, true, w, hgt),
                     default_h, default_ki, wl.t});
    for (const auto& wl : walls)
        v.push_back({std::string("wall_") + wl.id,
                     std::string("wall on the floor, ") + wl.what, wall_on_floor(wl.t, w, hgt),
                     default_h, default_ki, wl.t});
    v.push_back({"sphere_on_floor", "sphere resting on the floor; sphere and box closer than r",
                 sphere_on_floor(w, hgt)});
    v.push_back({"sphere_on_floor_ki1_5", "the same, kI = 1.5", sphere_on_floor(w, hgt, 1.5 * h)});
    v.back().ki = 1.5f;
    v.push_back({"sphere_on_floor_ki3", "the same, kI = 3", sphere_on_floor(w, hgt, 3 * h)});
    v.back().ki = 3;
    v.push_back({"grazing", "light 2 and camera 4 degrees above the floor", grazing(w, hgt)});
    v.push_back({"light_on_surface", "a light exactly on the sphere's top", light_on_surface(w, hgt)});
    v.push_back({"light_in_glass", "the light inside a semitransparent sphere (T = 0.6)",
                 light_in_glass(w, hgt)});
    return v;
}

}  // namespace lmm::stability
