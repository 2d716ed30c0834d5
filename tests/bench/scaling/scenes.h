// Scenes of the scaling benchmark (lmm-scaling), generated in code from the paper scene
// fig1.nff so that every sweep changes one thing: the number of lights, of primitives, or the
// image size. Random content comes from a fixed seed, so every run builds the same scenes.
#pragma once
#include <cstdint>
#include <vector>

#include "lmm/scene.h"
#include "nff_reader.h"

namespace lmm::bench::scaling {

/// Replaces the scene's lights by `n` lights of 1/n the first light's RGB intensity, evenly
/// spaced on a horizontal ring (perpendicular to the camera's up) of radius `radius` whose
/// centre is `height` above the centre of the scene's bounding box (lights excluded). With
/// n = 1 the single light sits on the ring, so every count shares the first ring position.
void ring_above(nff::NffScene* s, int n, double radius, double height);

/// Kinds of primitive-count scene.
enum class Crowd { spheres, mesh };

/// fig1's floor box (its 6 polygons, material and light, camera) with about `count` primitives
/// on it instead of the two spheres:
///  - spheres: `count` spheres resting on the floor at random places, radii uniform in
///    [0.5, 1.5] x a base radius chosen so that the spheres' footprints add up to a quarter of
///    the floor whatever the count (the picture keeps its make-up; spheres shrink as 1/sqrt N);
///  - mesh: one height field over the floor (sum of three waves of random phase, 0.05 to 1.0
///    above it) cut into a gx x gz lattice of 2 gx gz triangles with 2 gx gz close to `count`
///    (the surface stays the same, only its tessellation gets finer).
/// `typical_size` (when non-null) receives the size that the light mesh step h is compared
/// with: the base sphere radius, or the triangle edge (lattice cell side along x).
nff::NffScene crowd_scene(const nff::NffScene& fig1, Crowd kind, uint32_t count, uint64_t seed,
                          double* typical_size);

/// Object primitives of a crowd scene (its spheres or triangles, not the 6 floor polygons).
uint32_t crowd_count(const nff::NffScene& s, Crowd kind);

/// `count` cameras on a circular orbit about the vertical axis (the camera's up) through the
/// camera's `at` point, at the camera's height and distance; cameras[0] is the scene's own.
std::vector<Camera> orbit(const Camera& c, int count);

}  // namespace lmm::bench::scaling
