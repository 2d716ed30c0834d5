// Host-side driver shared by the demo, the tests and the benchmark: owns the memory the
// library asks for, builds grid and light mesh, and splits rendering over std::thread workers
// by row chunks (the library itself spawns no threads).
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lmm/render.h"

namespace lmm::host {

/// Heap block aligned to lmm::memory_alignment. resize keeps the block when it is large
/// enough (the contents are then kept too) and allocates only to grow.
class AlignedBuffer {
public:
    void resize(size_t bytes);
    void* data() { return ptr_; }
    size_t size() const { return size_; }
    size_t capacity() const { return capacity_; }

private:
    std::unique_ptr<unsigned char[]> raw_;
    void* ptr_ = nullptr;
    size_t size_ = 0, capacity_ = 0;
};

struct JobOptions {
    Method method = Method::lmm;
    Path path = Path::simd;
    float h = 0.15f, ki = 2.0f, ambient = 0.05f;
    bool spd = false;
    bool lmm_shortcuts = true;
    bool seal_solids = true;         // LightMeshParams::seal_solids
    bool cull_unseen_sides = false;  // LightMeshParams::cull_unseen_sides
    uint32_t max_depth = 5;
    float light_radius = 0.0f;   // area lights (RRTA): sphere radius and shadow rays per
    uint32_t light_samples = 0;  // light per point; 0 = point lights (RenderParams)
    int threads = 1;
    bool progress = false;  // percent done on stderr
};

/// Grid and light mesh of one scene, reusable across renders (a static scene).
struct Prepared {
    AlignedBuffer grid_mem, mesh_mem;
    Grid grid;
    LightMesh mesh;
    bool has_mesh = false;
    double grid_ms = 0, mesh_init_ms = 0, mesh_compute_ms = 0;
};

struct Frame {
    uint32_t width = 0, height = 0;
    std::vector<float> rgb;  // linear RGB, row 0 first
    RayStats stats;
    double render_ms = 0;
};

/// Builds the grid (precision of the path) and, for LMM, the light mesh. false + *error.
bool prepare(const SceneDesc& scene, const JobOptions& opt, Prepared* out, std::string* error);

/// Renders the scene's camera image with a prepared grid and mesh. false + *error.
bool render(const SceneDesc& scene, const Prepared& prep, const JobOptions& opt, Frame* out,
            std::string* error);

/// prepare + render.
bool run(const SceneDesc& scene, const JobOptions& opt, Prepared* prep, Frame* out,
         std::string* error);

/// Runs f(begin, end, worker) over [0, count) in chunks of `chunk` on `threads` workers: the
/// caller and threads of a pool that lives until the program ends.
void parallel_chunks(uint32_t count, uint32_t chunk, int threads,
                     const std::function<void(uint32_t, uint32_t, int)>& f);

}  // namespace lmm::host
