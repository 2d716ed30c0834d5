// The light mesh (SPEC section 3): visibility of every light at the nodes x = o + h (i, j, k)
// of a lattice over the scene's bounding box grown by r = kI h, stored as 8 bits per light per
// node and only for nodes a surface point can use: within r of a surface, not closer than
// eps = 1e-5 x diagonal to any surface, and (unless LightMeshParams::seal_solids is off) not
// inside an opaque closed convex solid the camera is outside of, which no ray enters.
//
// Storage: bricks of 4x4x4 nodes. A dense bitmap (one bit per brick) with a rank table says
// which bricks hold nodes; each such brick has a 24-byte record (64-bit node mask, index of
// its first node, and two class fields, a 64-bit mask and a word, that say which of its nodes
// share one visibility, for the exact shortcuts of rendering); node payloads are
// `light_count` bytes each. Rendering fills a cache of node certificates in the same block
// (2 bits per brick, 1 bit per node; another exact shortcut): the mesh is written by
// render_rows, atomically, and light_mesh_compute empties the cache of its bricks, so every
// brick must be computed before rendering (as the lights' visibility needs anyway). A byte q
// means visibility q / 255 (for light i, v = q * s_i / 255 with s_i = 1 without refraction),
// rounded half up: q = floor(255 v + 0.5).
//
// Building has two steps, both split into ranges for a job system: init lays out the node
// set (light_mesh_init, or begin / bricks / end to classify the candidate bricks on many
// threads), light_mesh_compute fills the visibility of a range of bricks (independent ranges
// may run in parallel).
#pragma once
#include <cstddef>
#include <cstdint>

#include "lmm/grid.h"

namespace lmm {

/// Which of the library's paths computes: the double reference or the port's SIMD kernels.
enum class Path : uint32_t { reference = 0, simd = 1 };

struct LightMeshParams {
    float h = 0.15f;   // lattice step, scene units, > 0
    float ki = 2.0f;   // interpolation factor, in (0, 4]; r = ki * h
    // Leave out the nodes inside opaque closed convex solids that the camera is outside of
    // (spheres, boxes, closed meshes of polygons and triangles): no ray reaches them, so no
    // shaded point can use them. The pictures stay the same; a render with a camera inside
    // such a solid fails until the mesh is built for it (see render_rows).
    bool seal_solids = true;
    // Also leave out the nodes near only an unseen side of a planar primitive: a side whose
    // half-space holds no primitive, light or camera, so that no ray can reach it (the
    // underside of a floor with nothing below). Same pictures, fewer nodes; but a render from
    // a camera in such a half-space fails until the mesh is built for it, so this suits a
    // mesh built for every frame rather than one reused along a camera path.
    bool cull_unseen_sides = false;
};

/// Largest kI: the candidate nodes of a point are at most (2 kI + 1)^3.
constexpr float max_ki = 4.0f;

struct LightMesh {
    const void* data = nullptr;
    Precision precision = Precision::f32;
    uint32_t dims[3] = {0, 0, 0};  // lattice nodes per axis
    uint32_t light_count = 0;
    uint32_t brick_count = 0;      // bricks that hold stored nodes
    uint64_t stored_nodes = 0;
    uint64_t sealed_nodes = 0;     // nodes within r of a surface left out as unreached
                                   // (inside sealed solids, near only unseen sides)
    uint64_t dense_nodes = 0;      // dims[0] * dims[1] * dims[2]
    size_t bytes = 0;              // memory in use
    size_t dense_bytes = 0;        // dense_nodes * light_count: a full lattice of bytes
    float h = 0, ki = 0, r = 0, eps = 0;
};

[[nodiscard]] Status light_mesh_required_bytes(const SceneDesc& scene, const Grid& grid,
                                               const LightMeshParams& params, size_t* bytes,
                                               Diagnostic* diag = nullptr);

/// Lays out the stored node set in `mem`; visibility is zero until light_mesh_compute.
/// During the call all `bytes` of `mem` may serve as scratch (the candidate bricks' node
/// masks, 8 bytes each, before the mesh is laid out); afterwards the mesh occupies the first
/// LightMesh::bytes. With too little memory (or none: mem null) it fails with
/// buffer_too_small and Diagnostic::bytes_needed, which is what light_mesh_required_bytes
/// returns: a host that keeps its block across builds can call init first and query only when
/// the block must grow. The same as light_mesh_init_begin, light_mesh_init_bricks over all
/// candidates, light_mesh_init_end.
[[nodiscard]] Status light_mesh_init(const SceneDesc& scene, const Grid& grid,
                                     const LightMeshParams& params, void* mem, size_t bytes,
                                     LightMesh* out, Diagnostic* diag = nullptr);

/// light_mesh_init in three calls, for a job system. begin marks the candidate bricks (those
/// that some primitive's box, grown by r, meets) and reports how many there are; bricks
/// classifies candidates [candidate_begin, candidate_end), and disjoint ranges may run on
/// different threads at once; end, once every candidate is classified exactly once, lays out
/// the mesh into *out (a missing or repeated range is reported, not guessed at). All three
/// take the same scene and grid, and the same block, which holds the init's state between the
/// calls. Memory failures are begin's (buffer_too_small with bytes_needed, as light_mesh_init);
/// end checks that the mesh fits, which it does in a block of light_mesh_required_bytes.
[[nodiscard]] Status light_mesh_init_begin(const SceneDesc& scene, const Grid& grid,
                                           const LightMeshParams& params, void* mem,
                                           size_t bytes, uint32_t* candidate_bricks,
                                           Diagnostic* diag = nullptr);
[[nodiscard]] Status light_mesh_init_bricks(const SceneDesc& scene, const Grid& grid, void* mem,
                                            uint32_t candidate_begin, uint32_t candidate_end,
                                            Diagnostic* diag = nullptr);
[[nodiscard]] Status light_mesh_init_end(const SceneDesc& scene, const Grid& grid, void* mem,
                                         LightMesh* out, Diagnostic* diag = nullptr);

/// Computes the visibility of bricks [brick_begin, brick_end) of mesh->brick_count, with the
/// path's kernels (the grid's precision must match the path: f64 for reference).
[[nodiscard]] Status light_mesh_compute(const SceneDesc& scene, const Grid& grid,
                                        const LightMesh& mesh, Path path, uint32_t brick_begin,
                                        uint32_t brick_end, Diagnostic* diag = nullptr);

}  // namespace lmm
