// lmm-bench: benchmark of the library's render paths and of the light meshes method.
// Prints Markdown tables on stdout (progress on stderr); every number is the median over
// --reps repetitions after one warm-up run, and the configurations compared in one table
// are run alternately within each repetition (A B A B ...) so that machine noise hits them
// alike. This is a benchmark, not a test: it never fails on a missed target, it reports it.
//
//   lmm-bench [--reps N] [--quick] [--csv DIR]
//
// Scenes are read from $LMM_SOURCE_DIR/demo/scenes/ (LMM_SOURCE_DIR defaults to ".").
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench_util.h"

namespace {

using namespace lmm;
using namespace lmm::bench;

const char* usage =
    "usage: lmm-bench [--reps N] [--quick] [--csv DIR]\n"
    "  --reps N   repetitions per configuration, median reported (default 5)\n"
    "  --quick    3 repetitions and fewer scenes, for a fast check\n"
    "  --csv DIR  also write every table as DIR/<table>.csv\n"
    "Scenes come from $LMM_SOURCE_DIR/demo/scenes/ (default: ./demo/scenes/).\n";

// ---------------------------------------------------------------------------------------------
// Table 1: rays per second, reference vs simd path, RRTA.

struct RayScene {
    const char* file;
    uint32_t w, h;
};

Table table_rays(const std::vector<RayScene>& scenes, int reps) {
    Table t;
    t.id = "rays_per_second";
    t.title = "1. RRTA rays per second, reference vs simd path";
    t.header = {"scene",          "image",          "threads",      "reference ms",
                "simd ms",        "rays (simd)",    "reference Mrays/s", "simd Mrays/s",
                "simd/reference", "target (>= 10 on fig1, 1 thread)"};
    const std::vector<int> threads = thread_counts();
    for (const RayScene& rs : scenes) {
        const nff::NffScene nffs = load(rs.file, rs.w, rs.h);
        const SceneDesc scene = nffs.desc();
        host::Prepared prep_ref, prep_simd;
        prepare_or_die(scene, job(Method::rrta, Path::reference, 1), &prep_ref);
        prepare_or_die(scene, job(Method::rrta, Path::simd, 1), &prep_simd);
        // Ray counts of each path and thread count (deterministic; kept from the last run).
        std::vector<RayStats> stats(threads.size() * 2);
        std::vector<Config> cfgs;
        for (size_t ti = 0; ti < threads.size(); ++ti) {
            for (int p = 0; p < 2; ++p) {
                const Path path = p == 0 ? Path::reference : Path::simd;
                const host::Prepared* prep = p == 0 ? &prep_ref : &prep_simd;
                const host::JobOptions o = job(Method::rrta, path, threads[ti]);
                RayStats* st = &stats[ti * 2 + size_t(p)];
                cfgs.push_back({std::string(p == 0 ? "reference" : "simd") + " " +
                                    std::to_string(threads[ti]) + "t ms",
                                [&scene, prep, o, st]() {
                                    host::Frame f;
                                    render_or_die(scene, *prep, o, &f);
                                    *st = f.stats;
                                    return std::vector<double>{f.render_ms};
                                }});
            }
        }
        const auto med = measure(std::string("rays ") + rs.file + " " + size_str(nffs), cfgs, reps);
        for (size_t ti = 0; ti < threads.size(); ++ti) {
            const double ms_ref = med[ti * 2][0], ms_simd = med[ti * 2 + 1][0];
            const uint64_t rays_ref = total_rays(stats[ti * 2]);
            const uint64_t rays_simd = total_rays(stats[ti * 2 + 1]);
            const double mr_ref = double(rays_ref) / (ms_ref * 1e3);
            const double mr_simd = double(rays_simd) / (ms_simd * 1e3);
            const double ratio = mr_simd / mr_ref;
            std::string target;
            if (std::strcmp(rs.file, "fig1.nff") == 0 && threads[ti] == 1)
                target = ratio >= 10 ? "target met (" + fmt("%.2f", ratio) + " >= 10)"
                                     : "target missed by " + fmt("%.2fx", 10 / ratio) + " (" +
                                           fmt("%.2f", ratio) + " < 10)";
            t.rows.push_back({rs.file, size_str(nffs), std::to_string(threads[ti]),
                              fmt("%.1f", ms_ref), fmt("%.1f", ms_simd), fmt_u(rays_simd),
                              fmt("%.2f", mr_ref), fmt("%.2f", mr_simd), fmt("%.2f", ratio),
                              target});
        }
    }
    t.notes = {
        "Rays = eye + reflect + refract + shadow rays of RayStats (each path's own count; they "
        "may differ by a few shadow rays), divided by the median render time (grid build "
        "excluded). Pixel-centre mode, RRTA, max depth 5; every scene at the size in the "
        "image column, the same for both paths."};
    return t;
}

// ---------------------------------------------------------------------------------------------
// Table 2: RRTA vs LMM frame time on fig1.

Table table_frame(int reps) {
    Table t;
    t.id = "rrta_vs_lmm";
    t.title = "2. RRTA vs LMM frame time, fig1.nff 640x480, h = 0.15, kI = 2, simd path";
    t.header = {"lights",         "threads",        "RRTA render ms", "LMM build ms",
                "LMM render ms",  "LMM frame ms",   "LMM frame / RRTA frame", "target"};
    const std::vector<int> threads = thread_counts();
    for (int lights : {1, 4}) {
        nff::NffScene nffs = load("fig1.nff", 640, 480);
        if (lights == 4) ring_lights(&nffs, 4, 3.0);
        const SceneDesc scene = nffs.desc();
        host::Prepared prep_rrta;
        prepare_or_die(scene, job(Method::rrta, Path::simd, 1), &prep_rrta);
        std::vector<Config> cfgs;
        for (int th : threads) {
            const host::JobOptions ro = job(Method::rrta, Path::simd, th);
            cfgs.push_back({"rrta " + std::to_string(th) + "t render", [&scene, &prep_rrta, ro]() {
                                host::Frame f;
                                render_or_die(scene, prep_rrta, ro, &f);
                                return std::vector<double>{f.render_ms};
                            }});
            host::JobOptions lo = job(Method::lmm, Path::simd, th);
            lo.h = 0.15f;
            lo.ki = 2.0f;
            // One Prepared per configuration, kept across runs: each run rebuilds grid and
            // mesh in the blocks of the previous run, as a game does per frame.
            auto kept = std::make_shared<host::Prepared>();
            cfgs.push_back({"lmm " + std::to_string(th) + "t build/render/frame",
                            [&scene, lo, kept]() {
                                host::Prepared& p = *kept;
                                prepare_or_die(scene, lo, &p);
                                host::Frame f;
                                render_or_die(scene, p, lo, &f);
                                const double build = p.mesh_init_ms + p.mesh_compute_ms;
                                return std::vector<double>{build, f.render_ms,
                                                           build + f.render_ms};
                            }});
        }
        const auto med = measure("frame fig1 " + std::to_string(lights) + " light(s)", cfgs, reps);
        for (size_t ti = 0; ti < threads.size(); ++ti) {
            const double rrta = med[ti * 2][0];
            const double build = med[ti * 2 + 1][0], render = med[ti * 2 + 1][1],
                         frame = med[ti * 2 + 1][2];
            const double ratio = frame / rrta;
            std::string target;
            if (lights == 1)
                target = ratio <= 1.5 ? "met (" + fmt("%.2f", ratio) + " <= 1.5)"
                                      : "missed by " + fmt("%.2fx", ratio / 1.5) + " (" +
                                            fmt("%.2f", ratio) + " > 1.5)";
            else
                target = ratio < 1 ? "met (LMM " + fmt("%.2fx", 1 / ratio) + " faster)"
                                   : "missed by " + fmt("%.2fx", ratio) + " (LMM slower)";
            t.rows.push_back({std::to_string(lights), std::to_string(threads[ti]),
                              fmt("%.1f", rrta), fmt("%.1f", build), fmt("%.1f", render),
                              fmt("%.1f", frame), fmt("%.2f", ratio), target});
        }
    }
    t.notes = {
        "Targets: LMM frame <= 1.5x RRTA frame with 1 light; LMM frame faster than RRTA from 4 "
        "lights on. LMM build = light_mesh_init + light_mesh_compute (both on the row's "
        "threads, rebuilt into the blocks of the previous run, as per frame in a game: one "
        "node set walk); LMM frame = build + render, median of the per-run sums. The grid build "
        "(needed by both) is excluded from both frames. 4 lights: the scene's light replaced "
        "by 4 lights of 1/4 its RGB intensity (0.25 each), on a ring of radius 3 around its "
        "position, at its height (plane perpendicular to the camera up)."};
    return t;
}

// ---------------------------------------------------------------------------------------------
// Table 3: light mesh build time and size.

Table table_mesh(int reps) {
    Table t;
    t.id = "light_mesh";
    t.title = "3. Light mesh build time and size, fig1.nff, kI = 2, simd path";
    t.header = {"h",          "threads",       "stored nodes", "dense nodes", "mesh bytes",
                "dense bytes", "bytes share %", "init ms",     "compute ms"};
    const nff::NffScene nffs = load("fig1.nff", 640, 480);
    const SceneDesc scene = nffs.desc();
    const std::vector<int> threads = thread_counts();
    const float hs[] = {0.05f, 0.15f, 0.3f};
    struct Size {
        uint64_t stored = 0, dense = 0;
        size_t bytes = 0, dense_bytes = 0;
    };
    std::vector<Size> sizes(3 * threads.size());
    std::vector<Config> cfgs;
    for (size_t hi = 0; hi < 3; ++hi)
        for (size_t ti = 0; ti < threads.size(); ++ti) {
            host::JobOptions o = job(Method::lmm, Path::simd, threads[ti]);
            o.h = hs[hi];
            o.ki = 2.0f;
            Size* sz = &sizes[hi * threads.size() + ti];
            auto kept = std::make_shared<host::Prepared>();  // blocks kept across runs
            cfgs.push_back({"h " + fmt("%.2f", double(hs[hi])) + " " +
                                std::to_string(threads[ti]) + "t init/compute",
                            [&scene, o, sz, kept]() {
                                host::Prepared& p = *kept;
                                prepare_or_die(scene, o, &p);
                                *sz = {p.mesh.stored_nodes, p.mesh.dense_nodes, p.mesh.bytes,
                                       p.mesh.dense_bytes};
                                return std::vector<double>{p.mesh_init_ms, p.mesh_compute_ms};
                            }});
        }
    const auto med = measure("light mesh fig1", cfgs, reps);
    for (size_t hi = 0; hi < 3; ++hi)
        for (size_t ti = 0; ti < threads.size(); ++ti) {
            const size_t i = hi * threads.size() + ti;
            const Size& s = sizes[i];
            const double share =
                s.dense_bytes ? 100.0 * double(s.bytes) / double(s.dense_bytes) : 0.0;
            t.rows.push_back({fmt("%.2f", double(hs[hi])), std::to_string(threads[ti]),
                              fmt_u(s.stored), fmt_u(s.dense), fmt_u(s.bytes),
                              fmt_u(s.dense_bytes), fmt("%.1f", share), fmt("%.2f", med[i][0]),
                              fmt("%.2f", med[i][1])});
        }
    t.notes = {
        "Stored nodes: nodes the light mesh keeps (within r of a surface); dense nodes: the "
        "full lattice. Mesh bytes: memory in use (bitmap, rank table, brick records, "
        "payloads); dense bytes: one byte per light per lattice node. Share = mesh / dense "
        "bytes. init = light_mesh_init (begin, the candidate bricks on the row's threads, end), compute = light_mesh_compute over "
        "all bricks on the row's threads. Each run rebuilds into the memory block of the "
        "previous one (kept from the warm-up), so init makes one walk; a host's first build "
        "(no block yet) adds the size walk, about as long again."};
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    set_program_name("lmm-bench");
    CommonArgs args;
    if (const int rc = parse_args(argc, argv, usage, &args); rc >= 0) return rc;
    const bool quick = args.quick;
    const int reps = args.reps ? args.reps : quick ? 3 : 5;
    const std::string csv_dir = args.dir;
    if (!csv_dir.empty() && !ensure_dir(csv_dir)) return 1;

    print_machine("lmm-bench", reps, quick);
    std::vector<RayScene> ray_scenes = {{"fig1.nff", 640, 480}, {"fig5.nff", 640, 480},
                                        {"balls.nff", 512, 512}, {"tetra.nff", 512, 512},
                                        {"gears.nff", 512, 512}};
    if (quick) ray_scenes = {{"fig1.nff", 640, 480}, {"tetra.nff", 512, 512}};

    std::vector<Table> tables;
    tables.push_back(table_rays(ray_scenes, reps));
    print_markdown(tables.back());
    tables.push_back(table_frame(reps));
    print_markdown(tables.back());
    tables.push_back(table_mesh(reps));
    print_markdown(tables.back());

    bool ok = true;
    if (!csv_dir.empty())
        for (const Table& t : tables) ok = write_csv(csv_dir, t) && ok;
    return ok ? 0 : 1;
}
