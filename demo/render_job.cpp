#include "render_job.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>

namespace lmm::host {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
        .count();
}

/// The library's message names the object and parameter at fault; `what` is added only when
/// it does not already lead the message.
std::string describe(const char* what, Status st, const Diagnostic& d) {
    const std::string msg = d.message;
    const std::string head = msg.rfind(what, 0) == 0 ? "" : std::string(what) + ": ";
    return head + msg + " (" + status_name(st) + ")";
}

}  // namespace

void AlignedBuffer::resize(size_t bytes) {
    // A block that is large enough is kept (rebuilding per frame reuses its memory, already
    // paged in); only growth allocates.
    if (bytes > capacity_) {
        raw_.reset(new unsigned char[bytes + memory_alignment]);
        const uintptr_t p = reinterpret_cast<uintptr_t>(raw_.get());
        ptr_ = raw_.get() + (memory_alignment - p % memory_alignment) % memory_alignment;
        capacity_ = bytes;
    }
    size_ = bytes;
}

namespace {

/// Worker threads kept for the whole run, as a game's job system keeps them: starting
/// threads for every call cost more than a light-mesh compute of fig1 takes (0.2 ms), and a
/// frame makes two such calls. The caller takes part as worker 0. Between jobs a helper first
/// spins for a while (a frame's jobs follow each other within microseconds, and waking a
/// sleeping thread takes tens of them), then sleeps; the caller likewise spins before it
/// sleeps on the helpers' finish.
class WorkerPool {
public:
    ~WorkerPool() {
        {
            std::lock_guard<std::mutex> lock(m_);
            stop_ = true;
        }
        start_.notify_all();
        for (std::thread& t : threads_) t.join();
    }
    /// body(0) on the caller and body(1 .. helpers) on helper threads; returns when all are
    /// done. One job at a time.
    void run(int helpers, const std::function<void(int)>& body) {
        std::lock_guard<std::mutex> one_job(job_);
        {
            std::lock_guard<std::mutex> lock(m_);
            while (int(threads_.size()) < helpers) {
                const int id = int(threads_.size());
                threads_.emplace_back([this, id] { serve(id); });
            }
            body_ = &body, wanted_ = helpers;
            pending_.store(helpers);
            generation_.fetch_add(1);
        }
        start_.notify_all();
        body(0);
        spin_until([this] { return pending_.load() == 0; });
        std::unique_lock<std::mutex> lock(m_);
        done_.wait(lock, [this] { return pending_.load() == 0; });
    }

private:
    /// Spins until ready() or about 0.2 ms have passed (not at all on one core, where the
    /// spinning thread would hold up the one it waits for).
    template <class F>
    static void spin_until(F&& ready) {
        static const bool cores = std::thread::hardware_concurrency() > 1;
        if (!cores) return;
        const auto t0 = std::chrono::steady_clock::now();
        for (int k = 1; !ready(); ++k)
            if (k % 256 == 0 &&
                std::chrono::steady_clock::now() - t0 > std::chrono::microseconds(200))
                return;
    }
    void serve(int id) {
        uint64_t seen = 0;
        for (;;) {
            spin_until([&] { return stop_.load() || generation_.load() != seen; });
            std::unique_lock<std::mutex> lock(m_);
            start_.wait(lock, [&] { return stop_.load() || generation_.load() != seen; });
            if (stop_.load()) return;
            seen = generation_.load();
            if (id >= wanted_) continue;
            const std::function<void(int)>* body = body_;
            lock.unlock();
            (*body)(id + 1);
            lock.lock();
            if (pending_.fetch_sub(1) == 1) done_.notify_one();
        }
    }
    std::mutex job_, m_;
    std::condition_variable start_, done_;
    std::vector<std::thread> threads_;
    const std::function<void(int)>* body_ = nullptr;  // written under m_ before generation_
    std::atomic<uint64_t> generation_{0};
    std::atomic<int> pending_{0};
    int wanted_ = 0;
    std::atomic<bool> stop_{false};
};

}  // namespace

void parallel_chunks(uint32_t count, uint32_t chunk, int threads,
                     const std::function<void(uint32_t, uint32_t, int)>& f) {
    std::atomic<uint32_t> next{0};
    const std::function<void(int)> worker = [&](int id) {
        for (;;) {
            const uint32_t b = next.fetch_add(chunk);
            if (b >= count) break;
            f(b, std::min(count, b + chunk), id);
        }
    };
    if (threads <= 1) {
        worker(0);
        return;
    }
    static WorkerPool pool;
    pool.run(threads - 1, worker);
}

bool prepare(const SceneDesc& scene, const JobOptions& opt, Prepared* out, std::string* error) {
    Diagnostic d;
    GridParams gp;
    gp.precision = opt.path == Path::reference ? Precision::f64 : Precision::f32;
    auto t0 = std::chrono::steady_clock::now();
    size_t bytes = 0;
    if (Status st = grid_required_bytes(scene, gp, &bytes, &d); st != Status::ok)
        return *error = describe("grid", st, d), false;
    out->grid_mem.resize(bytes);
    if (Status st = grid_build(scene, gp, out->grid_mem.data(), bytes, &out->grid, &d);
        st != Status::ok)
        return *error = describe("grid", st, d), false;
    out->grid_ms = ms_since(t0);
    out->has_mesh = false;
    if (opt.method != Method::lmm) return true;

    t0 = std::chrono::steady_clock::now();
    LightMeshParams lp;
    lp.h = opt.h;
    lp.ki = opt.ki;
    lp.seal_solids = opt.seal_solids;
    lp.cull_unseen_sides = opt.cull_unseen_sides;
    // The block kept from an earlier build is tried first: init_begin fails only when the
    // block is too small (or empty), and then reports the size the whole init needs, so only
    // growth costs the size query's walk. The candidate bricks are classified on the pool.
    out->mesh_mem.resize(out->mesh_mem.capacity());
    uint32_t candidates = 0;
    Status st = light_mesh_init_begin(scene, out->grid, lp, out->mesh_mem.data(),
                                      out->mesh_mem.size(), &candidates, &d);
    if (st == Status::buffer_too_small) {
        out->mesh_mem.resize(d.bytes_needed);
        st = light_mesh_init_begin(scene, out->grid, lp, out->mesh_mem.data(),
                                   out->mesh_mem.size(), &candidates, &d);
    }
    if (st != Status::ok) return *error = describe("light mesh", st, d), false;
    std::atomic<bool> classified{true};
    parallel_chunks(candidates, 64, opt.threads, [&](uint32_t b, uint32_t e, int) {
        Diagnostic dd;
        if (light_mesh_init_bricks(scene, out->grid, out->mesh_mem.data(), b, e, &dd) !=
            Status::ok)
            classified = false;
    });
    if (!classified) return *error = "light mesh: init failed", false;
    st = light_mesh_init_end(scene, out->grid, out->mesh_mem.data(), &out->mesh, &d);
    if (st != Status::ok) return *error = describe("light mesh", st, d), false;
    out->mesh_init_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    std::atomic<bool> ok{true};
    parallel_chunks(out->mesh.brick_count, 64, opt.threads, [&](uint32_t b, uint32_t e, int) {
        Diagnostic dd;
        if (light_mesh_compute(scene, out->grid, out->mesh, opt.path, b, e, &dd) != Status::ok)
            ok = false;
    });
    out->mesh_compute_ms = ms_since(t0);
    if (!ok) return *error = "light mesh: compute failed", false;
    out->has_mesh = true;
    return true;
}

bool render(const SceneDesc& scene, const Prepared& prep, const JobOptions& opt, Frame* out,
            std::string* error) {
    RenderParams rp;
    rp.method = opt.method;
    rp.path = opt.path;
    rp.ambient = opt.ambient;
    rp.spd_corners = opt.spd;
    rp.lmm_shortcuts = opt.lmm_shortcuts;
    rp.max_depth = opt.max_depth;
    rp.light_radius = opt.light_radius;
    rp.light_samples = opt.light_samples;
    const uint32_t W = scene.camera.width, H = scene.camera.height;
    out->width = W;
    out->height = H;
    out->rgb.assign(size_t(W) * H * 3, 0.0f);
    out->stats = RayStats{};
    const int threads = opt.threads < 1 ? 1 : opt.threads;
    std::vector<RayStats> stats(static_cast<size_t>(threads));
    std::vector<AlignedBuffer> scratch(static_cast<size_t>(threads));
    const size_t sbytes = render_scratch_bytes(scene, rp);
    for (AlignedBuffer& b : scratch) b.resize(sbytes);
    std::atomic<bool> ok{true};
    std::atomic<uint32_t> done{0};
    std::string first_error;
    std::mutex err_mu;
    const auto t0 = std::chrono::steady_clock::now();
    const uint32_t chunk = 4;
    parallel_chunks(H, chunk, threads, [&](uint32_t y0, uint32_t y1, int id) {
        Diagnostic d;
        const Status st =
            render_rows(scene, prep.grid, prep.has_mesh ? &prep.mesh : nullptr, rp, y0, y1,
                        out->rgb.data() + size_t(y0) * W * 3, scratch[size_t(id)].data(), sbytes,
                        &stats[size_t(id)], &d);
        if (st != Status::ok) {
            std::lock_guard<std::mutex> lock(err_mu);
            if (ok.exchange(false)) first_error = describe("render", st, d);
        }
        const uint32_t now = done.fetch_add(y1 - y0) + (y1 - y0);
        if (opt.progress && (now * 10 / H) != ((now - (y1 - y0)) * 10 / H))
            std::fprintf(stderr, "\rrendering %3u%%", now * 100 / H), std::fflush(stderr);
    });
    out->render_ms = ms_since(t0);
    if (opt.progress) std::fprintf(stderr, "\n");
    for (const RayStats& s : stats) out->stats.add(s);
    if (!ok) return *error = first_error, false;
    return true;
}

bool run(const SceneDesc& scene, const JobOptions& opt, Prepared* prep, Frame* out,
         std::string* error) {
    return prepare(scene, opt, prep, error) && render(scene, *prep, opt, out, error);
}

}  // namespace lmm::host
