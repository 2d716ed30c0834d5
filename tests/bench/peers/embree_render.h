// A Whitted renderer on Embree 3 that shades exactly as lmm does (SPEC 2: camera, Phong terms,
// turned normals, V = product of T along the shadow segment, lmm's spawn offset), so that its
// rays and pictures can be compared with lmm's one for one. Peer benchmark only.
//
// Modes: single rays (rtcIntersect1 / rtcOccluded1, pixel by pixel) or 16-wide packets
// (rtcIntersect16 / rtcOccluded16 over 4x4 pixel tiles; the shadow rays of a tile to one light
// form one packet). Secondary rays (max_depth > 1) are traced one by one in both modes.
//
// Area lights (soft shadows, for the equal-error comparison with LMM): each point light
// becomes a sphere of radius R around its position. V_R(i,P) = mean over N sample directions,
// drawn uniformly in solid angle inside the cone the sphere subtends from P, of the product of
// T along the sample ray up to the sphere (0 behind an opaque surface). Omega (and the n.l > 0
// test) stay those of the point light at the centre. Sampling is stratified: N = n^2, cell
// (a, b) of an n x n grid over (xi1, xi2) in [0,1)^2 gets one jittered point, with
// cos(theta) = 1 - xi1 (1 - cos(theta_max)), phi = 2 pi xi2 around the direction to the
// centre; the jitter is a hash of (seed, pixel, light, ray depth, sample). In packet mode the
// samples of one point and light go 16 to a packet.
#pragma once
#include <cstdint>
#include <vector>

#include "embree_scene.h"

namespace lmm::peers {

enum class TraceMode { single, packet16 };

struct EmbreeRenderOptions {
    TraceMode mode = TraceMode::packet16;
    int threads = 1;
    uint32_t max_depth = 1;  // 1 = eye rays and their shadow rays (direct light only)
    float ambient = 0.05f;
    int area_samples = 0;    // 0: point lights; else N = n^2 samples of a sphere light
    float area_radius = 0.5f;
    uint32_t seed = 1;
};

/// Rays traced, counted as lmm's RayStats counts them.
struct EmbreeCounts {
    uint64_t eye_rays = 0, eye_hit_rays = 0, reflect_rays = 0, refract_rays = 0,
             tir_events = 0, shadow_rays = 0;
    void add(const EmbreeCounts& o);
    uint64_t total() const { return eye_rays + reflect_rays + refract_rays + shadow_rays; }
};

struct EmbreeFrame {
    uint32_t width = 0, height = 0;
    std::vector<float> rgb;  // linear RGB, row 0 first
    EmbreeCounts counts;
    double render_ms = 0;    // wall clock of the whole image, threads included
};

/// Renders the scene's camera image (pixel centres) with the converted scene `es`.
void embree_render(const EmbreeScene& es, const SceneDesc& scene, const EmbreeRenderOptions& o,
                   EmbreeFrame* out);

}  // namespace lmm::peers
