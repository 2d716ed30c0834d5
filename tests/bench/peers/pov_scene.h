// POV-Ray copy of an lmm scene (peer benchmark only): writes a .pov file from the NFF data,
// runs `povray` on it and reads its 16-bit linear PPM back.
//
// Mapping (SPEC 2 -> POV-Ray 3.7):
// - camera: lmm's pinhole as explicit location / direction / right / up vectors (right and up
//   span the whole image: W and H pixel spacings s = 2 tan(angle/2) / (H - 1)), so pixel
//   centres get the same rays up to POV's half-pixel convention;
// - materials: pigment = colour with `transmit T`; finish ambient A Kd, diffuse Kd, phong Ks,
//   phong_size Shine, reflection Ks; interior ior. POV scales ambient and diffuse by (1 - T)
//   of a transmitting pigment, so those two are divided by (1 - T) to keep SPEC's terms;
//   `brilliance 1`, no fresnel, no fade, `assumed_gamma 1` (linear output);
// - shadows through transmitting surfaces are attenuated by T at each crossing (POV's
//   default, no refraction of shadow rays), as SPEC 2's V;
// - point light -> `area_light` of 8 x 8 points on a disc of radius R (`circular orient`: the
//   disc faces every shaded point, the silhouette of a sphere of radius R), `adaptive 1`,
//   no jitter (POV's default without the `jitter` keyword);
// - polygons and triangles as POV polygons/triangles (smooth_triangle with normals), spheres
//   as spheres; `max_trace_level` = lmm's max_depth.
#pragma once
#include <string>
#include <vector>

#include "lmm/scene.h"

namespace lmm::peers {

struct PovOptions {
    float ambient = 0.05f;
    float light_radius = 0.5f;  // 0: plain point light
    int area_grid = 8;          // area_light points per side
    int max_trace_level = 1;
};

/// Writes the scene as POV-Ray source. false + *error.
bool write_pov(const SceneDesc& scene, const PovOptions& o, const std::string& path,
               std::string* error);

/// Runs povray on `pov` into `ppm` (16-bit PPM, +A off) with `threads` render threads;
/// *wall_ms = wall clock of the whole process, *own_ms = POV-Ray's own parse + bounding +
/// trace times from its statistics (without process start-up and image output). Its console
/// output goes to ppm + ".log". false + *error.
bool run_povray(const std::string& pov, const std::string& ppm, int width, int height,
                int threads, double* wall_ms, double* own_ms, std::string* error);

/// Reads a binary PPM (8 or 16 bits) as linear RGB floats in [0, 1] (POV writes linear values
/// with assumed_gamma 1 and File_Gamma 1). false + *error.
bool read_ppm(const std::string& path, int* w, int* h, std::vector<float>* rgb,
              std::string* error);

}  // namespace lmm::peers
