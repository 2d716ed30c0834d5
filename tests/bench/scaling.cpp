// lmm-scaling: the papers' speed claim, that the light meshes method overtakes Whitted ray
// tracing with shadow rays (RRTA) as the number of lights, of primitives and of pixels grows.
// Frame times of RRTA and LMM (simd path) over three sweeps, with the light mesh built for
// every frame and built once and reused by a static scene over an orbit of 100 cameras; the
// crossover points; and the target, LMM reused: 64 lights <= 2x one light.
// Markdown on stdout (progress on stderr), CSV and PNG charts (gnuplot) into --out DIR.
// Every number is a median over --reps repetitions after one warm-up run, the configurations
// of one sweep run alternately (A B C ... A B C ...) so that machine noise hits them alike.
//
//   lmm-scaling [--reps N] [--quick] [--out DIR] [--more-lights] [--only-lights]
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <ctime>

#include "bench_util.h"
#include "scaling/scenes.h"

namespace {

using namespace lmm;
using namespace lmm::bench;
using namespace lmm::bench::scaling;

const char* usage =
    "usage: lmm-scaling [--reps N] [--quick] [--out DIR] [--more-lights] [--only-lights]\n"
    "  --reps N       repetitions per configuration, median reported (default 3)\n"
    "  --quick        fewer points, smaller images and views, for a check under a minute\n"
    "  --out DIR      CSV files and PNG charts (default out/bench/lmm-scaling)\n"
    "  --more-lights  sweep (a) on to 128 and 256 lights, past the issue's range\n"
    "  --only-lights  run sweep (a) alone (no other sweeps, target or checks)\n"
    "Scenes come from $LMM_SOURCE_DIR/demo/scenes/ (default: ./demo/scenes/); the chart\n"
    "script is $LMM_SOURCE_DIR/tests/bench/plots/scaling.gp.\n";

constexpr float mesh_h = 0.15f, mesh_ki = 2.0f;
constexpr int orbit_frames = 100;  // camera positions of the static scene
constexpr uint64_t seed = 20260315;
// The ring of sweep (a): radius 5 (inside the floor's 12 x 10 footprint), 6 units above the
// centre of fig1's bounding box (y = 7.75; fig1's own light is at y = 8).
constexpr double ring_radius = 5.0, ring_height = 6.0;

struct Settings {
    int reps = 3;
    bool quick = false;
    std::string out = "out/bench/lmm-scaling";
    int timing_views = 2;    // orbit cameras each sweep point is timed at
    int target_frames = 20;  // orbit cameras the target is timed at (of orbit_frames)
    bool more_lights = false;  // sweep (a) on to 128 and 256 lights (past the range)
    bool only_lights = false;  // sweep (a) alone
};

// ---------------------------------------------------------------------------------------------
// One sweep: points (scenes), each timed at a few orbit positions, RRTA and LMM, 1 and all
// threads.

struct Point {
    std::string label;  // x as shown in tables
    double x = 0;       // x of the chart
    nff::NffScene scene;
    std::vector<std::string> extra;  // scene columns of the CSV (see Sweep::extra_header)
};

/// Medians of one sweep point and thread count. *_cpu: CPU time of the calling thread, taken
/// only with 1 thread (where all the work runs on it); machine load that takes the CPU away
/// from the benchmark does not count in it, so it is the steadier figure on a shared machine.
struct Result {
    double rrta = 0, build = 0, init = 0, compute = 0, render = 0, frame = 0, reused = 0;
    double rrta_cpu = 0, build_cpu = 0, render_cpu = 0, frame_cpu = 0, reused_cpu = 0;
    RayStats rrta_stats, lmm_stats;
    uint64_t nodes = 0;
    size_t mesh_bytes = 0;
};

struct Sweep {
    std::string id, title, x_name;
    std::vector<int> threads = thread_counts();
    std::vector<std::string> extra_header;
    std::vector<Point> points;
    std::vector<std::vector<Result>> results;  // [thread index][point]
};

double thread_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double wall_ms() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

struct Times {
    double wall = 0, cpu = 0;
};

struct MeshTimes {
    Times total;
    double init = 0, compute = 0;  // wall ms of the two steps
};

/// Builds the light mesh of `scene` over an already built grid into *out (which then views
/// `grid`'s memory: only the mesh is new): light_mesh_required_bytes, light_mesh_init_begin,
/// its candidate bricks and then light_mesh_compute over all bricks on `threads` workers, and
/// light_mesh_init_end between them, as host::prepare does.
MeshTimes build_mesh(const SceneDesc& scene, const host::Prepared& grid, int threads,
                     host::Prepared* out, bool zero_memory = false) {
    MeshTimes t;
    const double w0 = wall_ms(), c0 = thread_cpu_ms();
    LightMeshParams lp;
    lp.h = mesh_h;
    lp.ki = mesh_ki;
    Diagnostic d;
    size_t bytes = 0;
    if (light_mesh_required_bytes(scene, grid.grid, lp, &bytes, &d) != Status::ok)
        die(std::string("light mesh size: ") + d.message);
    if (out->mesh_mem.size() != bytes) out->mesh_mem.resize(bytes);
    if (zero_memory) std::memset(out->mesh_mem.data(), 0, bytes);
    uint32_t candidates = 0;
    if (light_mesh_init_begin(scene, grid.grid, lp, out->mesh_mem.data(), bytes, &candidates,
                              &d) != Status::ok)
        die(std::string("light mesh init: ") + d.message);
    std::atomic<bool> ok{true};  // written by the workers
    host::parallel_chunks(candidates, 64, threads, [&](uint32_t b, uint32_t e, int) {
        Diagnostic dd;
        if (light_mesh_init_bricks(scene, grid.grid, out->mesh_mem.data(), b, e, &dd) !=
            Status::ok)
            ok = false;
    });
    if (!ok || light_mesh_init_end(scene, grid.grid, out->mesh_mem.data(), &out->mesh, &d) !=
                   Status::ok)
        die(std::string("light mesh init: ") + d.message);
    const double w1 = wall_ms();
    host::parallel_chunks(out->mesh.brick_count, 64, threads, [&](uint32_t b, uint32_t e, int) {
        Diagnostic dd;
        if (light_mesh_compute(scene, grid.grid, out->mesh, Path::simd, b, e, &dd) != Status::ok)
            ok = false;
    });
    if (!ok) die("light mesh compute failed");
    const double w2 = wall_ms(), c2 = thread_cpu_ms();
    out->grid = grid.grid;
    out->has_mesh = true;
    t.total = {w2 - w0, c2 - c0};
    t.init = w1 - w0;
    t.compute = w2 - w1;
    return t;
}

std::vector<SceneDesc> view_descs(const SceneDesc& base, const std::vector<Camera>& cams) {
    std::vector<SceneDesc> v;
    for (const Camera& c : cams) {
        SceneDesc d = base;
        d.camera = c;
        v.push_back(d);
    }
    return v;
}

/// `count` of the orbit's `orbit_frames` cameras, evenly spaced (the first is the scene's).
std::vector<Camera> timing_cameras(const Camera& c, int count) {
    const std::vector<Camera> all = orbit(c, orbit_frames);
    std::vector<Camera> out;
    for (int i = 0; i < count; ++i) out.push_back(all[size_t(i * orbit_frames / count)]);
    return out;
}

/// Mean render time over the views (host::render's own wall clock; CPU time of this thread
/// around the call, which also clears the output image: about 1 % of a frame).
Times render_views(const std::vector<SceneDesc>& views, const host::Prepared& p,
                   const host::JobOptions& o, RayStats* first_stats) {
    Times sum;
    for (size_t i = 0; i < views.size(); ++i) {
        host::Frame f;
        const double c0 = thread_cpu_ms();
        render_or_die(views[i], p, o, &f);
        sum.cpu += thread_cpu_ms() - c0;
        sum.wall += f.render_ms;
        if (i == 0) *first_stats = f.stats;
    }
    const double n = double(views.size());
    return {sum.wall / n, sum.cpu / n};
}

host::JobOptions lmm_job(int threads) {
    host::JobOptions o = job(Method::lmm, Path::simd, threads);
    o.h = mesh_h;
    o.ki = mesh_ki;
    return o;
}

void run_sweep(Sweep* sw, const Settings& st) {
    const std::vector<int>& threads = sw->threads;
    const size_t n = sw->points.size();
    std::vector<SceneDesc> descs(n);
    std::vector<std::vector<SceneDesc>> views(n);
    std::vector<host::Prepared> grids(n);
    sw->results.assign(threads.size(), std::vector<Result>(n));
    for (size_t i = 0; i < n; ++i) {
        descs[i] = sw->points[i].scene.desc();
        views[i] = view_descs(descs[i], timing_cameras(descs[i].camera, st.timing_views));
        prepare_or_die(descs[i], job(Method::rrta, Path::simd, 1), &grids[i]);
    }
    std::vector<Config> cfgs;
    for (size_t ti = 0; ti < threads.size(); ++ti)
        for (size_t i = 0; i < n; ++i) {
            Result* r = &sw->results[ti][i];
            const host::JobOptions ro = job(Method::rrta, Path::simd, threads[ti]);
            const host::JobOptions lo = lmm_job(threads[ti]);
            const std::vector<SceneDesc>* v = &views[i];
            const host::Prepared* g = &grids[i];
            const SceneDesc* d = &descs[i];
            const std::string tag = sw->points[i].label + " " + std::to_string(threads[ti]) + "t";
            cfgs.push_back({"rrta " + tag, [v, g, ro, r]() {
                                const Times t = render_views(*v, *g, ro, &r->rrta_stats);
                                return std::vector<double>{t.wall, t.cpu};
                            }});
            cfgs.push_back({"lmm " + tag, [v, d, g, lo, r]() {
                                host::Prepared p;
                                const MeshTimes b = build_mesh(*d, *g, lo.threads, &p);
                                const Times t = render_views(*v, p, lo, &r->lmm_stats);
                                r->nodes = p.mesh.stored_nodes;
                                r->mesh_bytes = p.mesh.bytes;
                                const Times bt = b.total;
                                return std::vector<double>{
                                    bt.wall, t.wall, bt.wall + t.wall,
                                    bt.wall / orbit_frames + t.wall, bt.cpu, t.cpu,
                                    bt.cpu + t.cpu, bt.cpu / orbit_frames + t.cpu, b.init,
                                    b.compute};
                            }});
        }
    const auto med = measure(sw->title, cfgs, st.reps);
    size_t c = 0;
    for (size_t ti = 0; ti < threads.size(); ++ti)
        for (size_t i = 0; i < n; ++i) {
            Result& r = sw->results[ti][i];
            r.rrta = med[c][0], r.rrta_cpu = med[c][1];
            ++c;
            const std::vector<double>& m = med[c++];
            r.build = m[0], r.render = m[1], r.frame = m[2], r.reused = m[3];
            r.build_cpu = m[4], r.render_cpu = m[5], r.frame_cpu = m[6], r.reused_cpu = m[7];
            r.init = m[8], r.compute = m[9];
        }
}

/// Which of a result's LMM frames, and which clock, a crossover or chart is about.
struct Series {
    bool reused, cpu;
    double lmm(const Result& r) const {
        return cpu ? (reused ? r.reused_cpu : r.frame_cpu) : (reused ? r.reused : r.frame);
    }
    double rrta(const Result& r) const { return cpu ? r.rrta_cpu : r.rrta; }
};

/// Where LMM / RRTA crosses 1 along the sweep, interpolated linearly in log x and log ratio;
/// or the closest ratio when it never does.
std::string crossovers(const Sweep& sw, size_t ti, Series se, const std::string& unit) {
    const std::vector<Result>& rs = sw.results[ti];
    auto ratio = [&](size_t i) { return se.lmm(rs[i]) / se.rrta(rs[i]); };
    std::string found;
    for (size_t i = 0; i + 1 < rs.size(); ++i) {
        const double q0 = std::log(ratio(i)), q1 = std::log(ratio(i + 1));
        if ((q0 > 0) == (q1 > 0) || q0 == q1) continue;
        const double lx0 = std::log(sw.points[i].x), lx1 = std::log(sw.points[i + 1].x);
        const double x = std::exp(lx0 + (lx1 - lx0) * q0 / (q0 - q1));
        found += std::string(found.empty() ? "" : "; ") +
                 (q1 < 0 ? "LMM faster from about " : "LMM faster below, slower from about ") +
                 fmt(x < 10 ? "%.2g" : "%.3g", x) + unit;
    }
    if (!found.empty()) return found;
    size_t best = 0;
    for (size_t i = 1; i < rs.size(); ++i)
        if (std::fabs(std::log(ratio(i))) < std::fabs(std::log(ratio(best)))) best = i;
    return std::string("no crossover in range (LMM ") +
           (ratio(best) > 1 ? "slower" : "faster") + " everywhere); closest LMM/RRTA " +
           fmt("%.2f", ratio(best)) + " at " + sw.points[best].label;
}

Table sweep_table(const Sweep& sw) {
    Table t;
    t.id = sw.id;
    t.title = sw.title;
    t.header = {sw.x_name,        "threads",          "RRTA ms",       "LMM build ms",
                "LMM render ms",  "LMM per-frame ms", "LMM reused ms", "per-frame / RRTA",
                "reused / RRTA",  "CPU: per-frame / RRTA", "CPU: reused / RRTA"};
    const std::vector<int>& threads = sw.threads;
    for (size_t ti = 0; ti < threads.size(); ++ti)
        for (size_t i = 0; i < sw.points.size(); ++i) {
            const Result& r = sw.results[ti][i];
            const bool cpu = threads[ti] == 1;
            t.rows.push_back({sw.points[i].label, std::to_string(threads[ti]),
                              fmt("%.2f", r.rrta), fmt("%.2f", r.build), fmt("%.2f", r.render),
                              fmt("%.2f", r.frame), fmt("%.2f", r.reused),
                              fmt("%.2f", r.frame / r.rrta), fmt("%.2f", r.reused / r.rrta),
                              cpu ? fmt("%.2f", r.frame_cpu / r.rrta_cpu) : "",
                              cpu ? fmt("%.2f", r.reused_cpu / r.rrta_cpu) : ""});
        }
    return t;
}

/// The CSV the chart script reads: x first, rows of 1 thread before rows of all threads.
Table sweep_csv(const Sweep& sw) {
    Table t;
    t.id = sw.id;
    t.header = {"x",            "label",          "threads",          "rrta_ms",
                "lmm_build_ms", "lmm_render_ms",  "lmm_frame_ms",     "lmm_reused_ms",
                "rrta_cpu_ms",  "lmm_build_cpu_ms", "lmm_render_cpu_ms", "lmm_frame_cpu_ms",
                "lmm_reused_cpu_ms", "lmm_init_ms", "lmm_compute_ms", "rrta_shadow_rays",
                "lmm_shadow_rays", "lmm_points",  "lmm_node_tests",   "mesh_nodes",
                "mesh_bytes"};
    for (const std::string& e : sw.extra_header) t.header.push_back(e);
    const std::vector<int>& threads = sw.threads;
    for (size_t ti = 0; ti < threads.size(); ++ti)
        for (size_t i = 0; i < sw.points.size(); ++i) {
            const Result& r = sw.results[ti][i];
            const bool cpu = threads[ti] == 1;
            auto c = [cpu](double v) { return cpu ? fmt("%.3f", v) : std::string(); };
            std::vector<std::string> row = {
                fmt("%.6g", sw.points[i].x), sw.points[i].label, std::to_string(threads[ti]),
                fmt("%.3f", r.rrta), fmt("%.3f", r.build), fmt("%.3f", r.render),
                fmt("%.3f", r.frame), fmt("%.3f", r.reused), c(r.rrta_cpu), c(r.build_cpu),
                c(r.render_cpu), c(r.frame_cpu), c(r.reused_cpu), fmt("%.3f", r.init),
                fmt("%.3f", r.compute), fmt_u(r.rrta_stats.shadow_rays),
                fmt_u(r.lmm_stats.shadow_rays), fmt_u(r.lmm_stats.lmm_points),
                fmt_u(r.lmm_stats.node_tests), fmt_u(r.nodes), fmt_u(r.mesh_bytes)};
            for (const std::string& e : sw.points[i].extra) row.push_back(e);
            t.rows.push_back(row);
        }
    return t;
}

void report_sweep(Sweep* sw, const Settings& st, const std::string& unit,
                  std::vector<std::string> notes) {
    run_sweep(sw, st);
    Table t = sweep_table(*sw);
    const std::vector<int>& threads = sw->threads;
    t.notes.push_back("Crossovers (LMM frame = RRTA frame):");
    t.notes.push_back("");
    for (size_t ti = 0; ti < threads.size(); ++ti) {
        const std::string th =
            std::to_string(threads[ti]) + " thread" + (threads[ti] > 1 ? "s" : "");
        for (bool cpu : {false, true}) {
            if (cpu && threads[ti] != 1) continue;
            const std::string clock = cpu ? " (CPU time)" : "";
            t.notes.push_back("- LMM built per frame, " + th + clock + ": " +
                              crossovers(*sw, ti, {false, cpu}, unit) + ".");
            t.notes.push_back("- LMM reused (static scene), " + th + clock + ": " +
                              crossovers(*sw, ti, {true, cpu}, unit) + ".");
        }
    }
    t.notes.push_back("");
    for (std::string& n : notes) t.notes.push_back(std::move(n) + "\n");
    t.notes.push_back("![" + sw->title + "](lmm-scaling/" + sw->id + ".png)");
    print_markdown(t);
    if (!write_csv(st.out, sweep_csv(*sw))) die("cannot write the CSV of " + sw->id);
}

// ---------------------------------------------------------------------------------------------
// The sweeps.

std::string views_note(const Settings& st) {
    return "Each point is timed at " + std::to_string(st.timing_views) + " of the " +
           std::to_string(orbit_frames) +
           " orbit cameras (evenly spaced; the first is the scene's own) and the render times "
           "are their mean. RRTA ms = render. LMM build = light_mesh_required_bytes + "
           "light_mesh_init (both walk the node set; the size query on one thread, the init's "
           "candidate bricks on the row's threads) + light_mesh_compute (on the row's "
           "threads), over the grid built beforehand. LMM per-frame = build + render (a "
           "dynamic scene "
           "builds the mesh for every frame); LMM reused = build / " +
           std::to_string(orbit_frames) +
           " + render (a static scene builds it once for an orbit of " +
           std::to_string(orbit_frames) +
           " frames). Medians over the repetitions of each run's values. CPU columns: the same "
           "ratios in CPU time of the one thread (1-thread rows only; machine load does not "
           "count in it). The grid build, "
           "needed by both methods alike, is in neither frame. simd path, h = 0.15, kI = 2 "
           "(r = 0.3), shortcuts on, max depth 5, pixel centres.";
}

Sweep lights_sweep(const Settings& st) {
    Sweep sw;
    sw.id = "lights";
    sw.x_name = "lights";
    const nff::NffScene fig1 = st.quick ? load("fig1.nff", 320, 240) : load("fig1.nff");
    sw.title = "(a) Lights on a ring above fig1.nff, " + size_str(fig1);
    std::vector<int> counts =
        st.quick ? std::vector<int>{1, 8, 64} : std::vector<int>{1, 2, 4, 8, 16, 32, 64};
    if (st.more_lights) counts.insert(counts.end(), {128, 256});
    for (int c : counts) {
        Point p;
        p.label = std::to_string(c);
        p.x = c;
        p.scene = fig1;
        ring_above(&p.scene, c, ring_radius, ring_height);
        sw.points.push_back(std::move(p));
    }
    return sw;
}

Sweep crowd_sweep(const Settings& st, Crowd kind) {
    Sweep sw;
    const bool spheres = kind == Crowd::spheres;
    sw.id = spheres ? "primitives_spheres" : "primitives_mesh";
    sw.x_name = spheres ? "spheres" : "triangles";
    sw.extra_header = {"primitives_with_floor", "object_size", "object_size_over_h"};
    const nff::NffScene fig1 = st.quick ? load("fig1.nff", 320, 240) : load("fig1.nff");
    sw.title = std::string("(b) ") + (spheres ? "Random spheres" : "Triangle mesh (height field)") +
               " on fig1's floor, " + size_str(fig1) + ", fig1's light";
    const std::vector<uint32_t> counts =
        st.quick ? std::vector<uint32_t>{10, 1000, 100000}
                 : std::vector<uint32_t>{10, 100, 1000, 10000, 100000};
    // One thread only: the large scenes' builds (about a second each at 100 000) would take
    // the run past its time budget with a second thread count.
    sw.threads = {1};
    for (uint32_t c : counts) {
        Point p;
        double size = 0;
        p.scene = crowd_scene(fig1, kind, c, seed, &size);
        const uint32_t actual = crowd_count(p.scene, kind);
        p.label = std::to_string(actual);
        p.x = actual;
        p.extra = {std::to_string(actual + p.scene.polygons.size()), fmt("%.4g", size),
                   fmt("%.3g", size / double(mesh_h))};
        sw.points.push_back(std::move(p));
    }
    return sw;
}

Sweep resolution_sweep(const Settings& st) {
    Sweep sw;
    sw.id = "resolution";
    sw.x_name = "image";
    sw.extra_header = {"width", "height"};
    sw.title = "(c) Image size, fig1.nff (one light)";
    struct Size {
        uint32_t w, h;
    };
    const std::vector<Size> sizes =
        st.quick ? std::vector<Size>{{160, 120}, {640, 480}, {1920, 1080}}
                 : std::vector<Size>{{160, 120}, {320, 240}, {640, 480}, {960, 720},
                                     {1280, 960}, {1920, 1080}};
    for (const Size& s : sizes) {
        Point p;
        p.scene = load("fig1.nff", s.w, s.h);
        p.label = size_str(p.scene);
        p.x = double(s.w) * s.h / 1e6;
        p.extra = {std::to_string(s.w), std::to_string(s.h)};
        sw.points.push_back(std::move(p));
    }
    return sw;
}

// ---------------------------------------------------------------------------------------------
// The grid and the light mesh must not depend on the camera, or a static scene could not reuse
// them. Checked by building both for several orbit cameras: equal bytes, and equal pictures
// from the reused mesh and a freshly built one.

struct Independence {
    std::string scene;
    int cameras = 0;
    bool grid_equal = true, mesh_equal = true;
    float max_pixel_diff = 0;
};

/// Grid (f32) and light mesh in zero-filled memory, so that bytes the builds leave unwritten
/// (alignment padding) compare equal; memory of the right size already in *out is reused, so
/// that the pointers the structures hold into themselves compare equal too.
void prepare_zeroed(const SceneDesc& scene, host::Prepared* out) {
    GridParams gp;
    gp.precision = Precision::f32;
    Diagnostic d;
    size_t bytes = 0;
    if (grid_required_bytes(scene, gp, &bytes, &d) != Status::ok)
        die(std::string("grid size: ") + d.message);
    if (out->grid_mem.size() != bytes) out->grid_mem.resize(bytes);
    std::memset(out->grid_mem.data(), 0, bytes);
    if (grid_build(scene, gp, out->grid_mem.data(), bytes, &out->grid, &d) != Status::ok)
        die(std::string("grid: ") + d.message);
    const host::Prepared& grid_only = *out;
    build_mesh(scene, grid_only, 2, out, true);
}

std::vector<unsigned char> bytes_of(host::AlignedBuffer& b, size_t n) {
    const auto* p = static_cast<const unsigned char*>(b.data());
    return std::vector<unsigned char>(p, p + n);
}

Independence check_independence(const std::string& name, const nff::NffScene& s, int cameras) {
    Independence out;
    out.scene = name;
    out.cameras = cameras;
    const SceneDesc base = s.desc();
    const host::JobOptions o = lmm_job(2);
    host::Prepared reused, work;
    prepare_zeroed(base, &reused);
    prepare_zeroed(base, &work);
    const std::vector<unsigned char> grid0 = bytes_of(work.grid_mem, work.grid.bytes);
    const std::vector<unsigned char> mesh0 = bytes_of(work.mesh_mem, work.mesh.bytes);
    const std::vector<SceneDesc> views = view_descs(base, timing_cameras(base.camera, cameras));
    for (size_t i = 1; i < views.size(); ++i) {
        prepare_zeroed(views[i], &work);  // rebuilt in the same memory for the other camera
        out.grid_equal = out.grid_equal && bytes_of(work.grid_mem, work.grid.bytes) == grid0;
        out.mesh_equal = out.mesh_equal && bytes_of(work.mesh_mem, work.mesh.bytes) == mesh0;
        host::Frame a, b;
        render_or_die(views[i], reused, o, &a);
        render_or_die(views[i], work, o, &b);
        for (size_t k = 0; k < a.rgb.size(); ++k)
            out.max_pixel_diff = std::max(out.max_pixel_diff, std::fabs(a.rgb[k] - b.rgb[k]));
    }
    return out;
}

Table independence_table(const Settings& st) {
    Table t;
    t.id = "camera_independence";
    t.title = "Grid and light mesh do not depend on the camera";
    t.header = {"scene", "orbit cameras", "grid bytes equal", "mesh bytes equal",
                "max pixel difference, reused vs fresh"};
    const uint32_t w = 160, h = 120;  // small pictures: the check is of the structures
    const nff::NffScene fig1 = load("fig1.nff", w, h);
    std::vector<std::pair<std::string, nff::NffScene>> scenes;
    scenes.push_back({"fig1.nff", fig1});
    nff::NffScene ring = fig1;
    ring_above(&ring, 64, ring_radius, ring_height);
    scenes.push_back({"fig1, 64 lights on the ring", ring});
    scenes.push_back({"1000 spheres", crowd_scene(fig1, Crowd::spheres, 1000, seed, nullptr)});
    scenes.push_back({"height field, ~1000 triangles",
                      crowd_scene(fig1, Crowd::mesh, 1000, seed, nullptr)});
    const int cameras = st.quick ? 2 : 4;
    for (const auto& [name, s] : scenes) {
        const Independence r = check_independence(name, s, cameras);
        t.rows.push_back({r.scene, std::to_string(r.cameras), r.grid_equal ? "yes" : "NO",
                          r.mesh_equal ? "yes" : "NO", fmt("%.3g", double(r.max_pixel_diff))});
    }
    t.notes = {"Grid and light mesh built for orbit camera 0 and again, into the same "
               "zero-filled memory (the structures hold pointers into themselves), for each "
               "other checked camera (evenly spaced over the " + std::to_string(orbit_frames) +
               "-camera orbit), compared byte for byte over the bytes in use; then each camera's "
               "picture rendered with the camera-0 grid and mesh (reused) and with its own "
               "(fresh), " +
               std::to_string(w) + "x" + std::to_string(h) + ", LMM h = 0.15, kI = 2."};
    return t;
}

// ---------------------------------------------------------------------------------------------
// The target: LMM with the light mesh reused, 64 lights <= 2x one light, over the whole
// orbit.

struct OrbitResult {
    double build = 0, render = 0, frame = 0;              // wall ms; render, frame: per frame
    double build_cpu = 0, render_cpu = 0, frame_cpu = 0;  // CPU ms of the (one) thread
};

/// One orbit of a static scene: build the mesh once, render every view with it.
std::vector<double> run_orbit(const SceneDesc& d, const host::Prepared& grid,
                              const std::vector<SceneDesc>& views, const host::JobOptions& o) {
    host::Prepared p;
    const MeshTimes b = build_mesh(d, grid, o.threads, &p);
    RayStats s;
    const Times t = render_views(views, p, o, &s);
    return {b.total.wall, t.wall, b.total.wall / orbit_frames + t.wall,
            b.total.cpu,  t.cpu,  b.total.cpu / orbit_frames + t.cpu};
}

Table target_table(const Settings& st) {
    const nff::NffScene fig1 = st.quick ? load("fig1.nff", 320, 240) : load("fig1.nff");
    const int counts[2] = {1, 64};
    std::vector<nff::NffScene> scenes(2, fig1);
    std::vector<SceneDesc> descs(2);
    std::vector<std::vector<SceneDesc>> views(2);
    std::vector<host::Prepared> grids(2);
    for (size_t i = 0; i < 2; ++i) {
        ring_above(&scenes[i], counts[i], ring_radius, ring_height);
        descs[i] = scenes[i].desc();
        // All 100 orbit cameras, or (--quick) fewer spread over the orbit.
        views[i] = view_descs(descs[i], timing_cameras(descs[i].camera, st.target_frames));
        prepare_or_die(descs[i], job(Method::rrta, Path::simd, 1), &grids[i]);
    }
    // One thread, so that the CPU clock holds the whole frame; the orbit's first frames warm
    // the caches, so no separate warm-up run. 1 light and 64 lights alternate.
    const host::JobOptions o = lmm_job(1);
    std::vector<std::vector<std::vector<double>>> samples(2);  // [config][rep][metric]
    std::fprintf(stderr, "target: orbit of %d frames, 1 vs 64 lights, 1 thread", st.target_frames);
    for (int rep = 0; rep < st.reps; ++rep) {
        std::fprintf(stderr, ", rep %d/%d", rep + 1, st.reps);
        std::fflush(stderr);
        for (size_t i = 0; i < 2; ++i) samples[i].push_back(run_orbit(descs[i], grids[i], views[i], o));
    }
    std::fprintf(stderr, "\n");
    std::vector<OrbitResult> res(2);
    for (size_t i = 0; i < 2; ++i) {
        std::vector<double> m(6);
        for (size_t k = 0; k < 6; ++k) {
            std::vector<double> v;
            for (const auto& rep : samples[i]) v.push_back(rep[k]);
            m[k] = median(v);
        }
        res[i] = {m[0], m[1], m[2], m[3], m[4], m[5]};
        std::fprintf(stderr, "  lmm reused %2d light(s) build %.2f render %.2f frame %.2f ms "
                             "(CPU %.2f %.2f %.2f)\n",
                     counts[i], m[0], m[1], m[2], m[3], m[4], m[5]);
    }
    Table t;
    t.id = "target_64_vs_1";
    t.title = "Target: LMM reused, 64 lights / 1 light frame time (target <= 2x), fig1.nff " +
              size_str(fig1) + ", 1 thread";
    t.header = {"lights", "build ms (once)", "render ms / frame", "frame ms (build/100 + render)",
                "frame / 1-light frame", "CPU: build ms", "CPU: render ms", "CPU: frame ms",
                "CPU: frame / 1-light frame"};
    for (size_t i = 0; i < 2; ++i) {
        const OrbitResult& r = res[i];
        t.rows.push_back({std::to_string(counts[i]), fmt("%.2f", r.build), fmt("%.2f", r.render),
                          fmt("%.2f", r.frame), fmt("%.2f", r.frame / res[0].frame),
                          fmt("%.2f", r.build_cpu), fmt("%.2f", r.render_cpu),
                          fmt("%.2f", r.frame_cpu), fmt("%.2f", r.frame_cpu / res[0].frame_cpu)});
    }
    // The verdict goes by CPU time: on this shared machine the wall clock of one thread
    // mostly measures the other work; the wall-clock ratio is given beside it.
    const double ratio = res[1].frame_cpu / res[0].frame_cpu, ratio_wall = res[1].frame / res[0].frame;
    const std::string verdict =
        ratio <= 2 ? "**Target met**: 64 lights cost " + fmt("%.2f", ratio) + "x one light (<= 2)"
                   : "**Target missed by " + fmt("%.2fx", ratio / 2) + "**: 64 lights cost " +
                         fmt("%.2f", ratio) + "x one light (target <= 2)";
    t.notes = {
        verdict + " in CPU time; " + fmt("%.2f", ratio_wall) + "x in wall-clock time. Of the "
            "64-light frame (CPU time), " + fmt("%.2f", res[1].build_cpu / orbit_frames) +
            " ms is the build's share and " + fmt("%.2f", res[1].render_cpu) +
            " ms the render (" + fmt("%.2f", res[1].render_cpu / res[0].render_cpu) +
            "x the 1-light render).",
        "",
        "The light mesh is built once per repetition and reused for " +
            std::to_string(st.target_frames) + " cameras evenly spaced on the " +
            std::to_string(orbit_frames) + "-camera orbit (every " +
            std::to_string(orbit_frames / st.target_frames) +
            "th, to keep the run short; the build is still shared by " +
            std::to_string(orbit_frames) + " frames); render = mean over them; frame = build / " +
            std::to_string(orbit_frames) + " + render. Medians over " +
            std::to_string(st.reps) + " orbits each, 1 and 64 lights alternating. Lights on the "
            "ring of sweep (a), each 1/n of fig1's intensity. CPU = CPU time of the rendering "
            "thread (load on the machine does not count in it)."};
    return t;
}

// ---------------------------------------------------------------------------------------------

std::string source_dir() {
    const char* env = std::getenv("LMM_SOURCE_DIR");
    return env && *env ? env : ".";
}

/// Draws the charts from the CSV files; a missing gnuplot is reported, not fatal.
void draw_charts(const std::string& out) {
    const std::string script = source_dir() + "/tests/bench/plots/scaling.gp";
    const std::string cmd = "gnuplot -e \"dir='" + out + "'\" '" + script + "'";
    if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "lmm-scaling: charts not drawn (%s failed; is gnuplot-nox "
                             "installed?)\n", cmd.c_str());
}

}  // namespace

int main(int argc, char** argv) {
    set_program_name("lmm-scaling");
    Settings st;
    CommonArgs args;
    const int rc = parse_args(argc, argv, usage, &args, [&](int, char** argv_, int* i) {
        const std::string a = argv_[*i];
        if (a == "--more-lights") st.more_lights = true;
        else if (a == "--only-lights") st.only_lights = true;
        else return ArgStatus::unknown;
        return ArgStatus::taken;
    });
    if (rc >= 0) return rc;
    st.quick = args.quick;
    if (!args.dir.empty()) st.out = args.dir;
    if (args.reps) st.reps = args.reps;
    if (st.quick) {
        st.timing_views = 1;
        st.target_frames = 10;
        if (!args.reps) st.reps = 1;
    }
    if (!ensure_dir(st.out)) return 1;

    print_machine("lmm-scaling: RRTA vs LMM as lights, primitives and pixels grow", st.reps,
                  st.quick);
    const std::string views = views_note(st);

    Sweep lights = lights_sweep(st);
    report_sweep(&lights, st, " lights",
                 {views,
                  "Lights: fig1's light replaced by n lights of 1/n its intensity on a horizontal "
                  "ring of radius " + fmt("%.0f", ring_radius) + " centred " +
                      fmt("%.0f", ring_height) +
                      " above the centre of the scene's bounding box (y = 7.75; fig1's light is "
                      "at y = 8); one light sits on the ring too."});

    if (st.only_lights) {
        draw_charts(st.out);
        return 0;
    }
    for (Crowd kind : {Crowd::spheres, Crowd::mesh}) {
        Sweep sw = crowd_sweep(st, kind);
        const std::string sizes =
            kind == Crowd::spheres
                ? "Spheres resting on the floor at random places (seed " + std::to_string(seed) +
                      "), radius uniform in [0.5, 1.5] x a base radius b with N pi b^2 (13/12) = "
                      "a quarter of the floor's 120 square units: b = 0.94 at 10 spheres, "
                      "0.094 at 1000, 0.0094 at 100 000. b / h is in the CSV: below about "
                      "1000 spheres an object spans several mesh steps; above, spheres are "
                      "smaller than h = 0.15 (and than r = 0.3), so LMM blurs their shadows "
                      "into a mean, as a light of radius ~r would."
                : "One height field 0.05 to 1.0 above the floor (three waves of wavelength 3-6 "
                  "and random phase, seed " + std::to_string(seed) +
                      ") on a gx x gz lattice, 2 gx gz triangles; the surface is the same at "
                      "every count, so the light mesh (h = 0.15, r = 0.3) describes the same "
                      "shadows while triangles shrink from 3 units to 0.07 (edge / h in the "
                      "CSV).";
        report_sweep(&sw, st, " primitives",
                     {views, sizes,
                      "x = object primitives (spheres or triangles); the scene has 6 more, "
                      "the floor box's polygons. fig1's camera and light (one light)."});
    }

    Sweep res = resolution_sweep(st);
    report_sweep(&res, st, " Mpixels",
                 {views, "x = image size; fig1.nff with its one light, the camera's vertical "
                         "field of view fixed (wider images see more at the sides). Crossovers "
                         "in million pixels."});

    std::printf("## LMM / RRTA along each sweep\n\n![LMM / RRTA frame time, 1 thread, CPU time]"
                "(lmm-scaling/ratios.png)\n\n");
    const Table target = target_table(st);
    print_markdown(target);
    if (!write_csv(st.out, target)) return 1;
    const Table ind = independence_table(st);
    print_markdown(ind);
    if (!write_csv(st.out, ind)) return 1;
    draw_charts(st.out);
    return 0;
}
