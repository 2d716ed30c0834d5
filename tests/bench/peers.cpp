// lmm-peers: lmm's simd path side by side with the ray tracers users would pick instead, in one
// run (issue 3, section 3): Embree 3 (single rays and 16-wide packets, same scenes, same rays,
// same shading) and POV-Ray (area light). Markdown on stdout, CSV, images and charts in --out.
// Every time is the median over --reps alternating repetitions after a warm-up (measure()).
//
//   lmm-peers [--reps N] [--quick] [--out DIR] [--scene FILE]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <time.h>

#include "bench_util.h"
#include "image_io.h"
#include "image_metrics.h"
#include "peers/embree_render.h"
#include "peers/embree_scene.h"
#include "peers/pov_scene.h"

namespace {

using namespace lmm;
using namespace lmm::bench;
using namespace lmm::peers;

const char* usage =
    "usage: lmm-peers [--reps N] [--quick] [--out DIR]\n"
    "  --reps N   repetitions per configuration, median reported (default 5; 3 with --quick)\n"
    "  --quick    fewer scenes, smaller images, fewer samples: a check in under a minute\n"
    "  --out DIR  CSV tables, images, .pov file and chart data (default out/bench/lmm-peers)\n"
    "  --scene F  only table 1, on demo/scenes/F at its own resolution (for a profile)\n";

struct Options {
    int reps = 5;
    bool quick = false;
    std::string out = "out/bench/lmm-peers";
    std::string scene;  // --scene: only table 1 on this scene (for profiling)
};

/// CPU time of this process so far (all threads), ms. Beside the wall clock
/// because this 2-vCPU machine is shared: the CPU time a render costs does not include the
/// time its threads wait for a core.
double process_cpu_ms() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);  // scheduler-accurate, unlike getrusage ticks
    return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

std::string thread_label(int t) { return std::to_string(t) + "t"; }

double mrays(uint64_t rays, double ms) { return double(rays) / (ms * 1e3); }

double rel_diff_pct(uint64_t a, uint64_t b) {
    return b ? 100.0 * (double(a) - double(b)) / double(b) : (a ? 100.0 : 0.0);
}

void build_or_die(const SceneDesc& scene, EmbreeScene* es) {
    std::string error;
    if (!es->build(scene, &error)) die("embree: " + error);
}

/// One ratio of the summary chart: lmm speed / peer speed (> 1: lmm faster).
struct Ratio {
    std::string label;
    double value;
    int group;  // 1 Embree rays/s, 2 Whitted frame, 3 soft shadows, 4 POV-Ray (chart colours)
};

// ---------------------------------------------------------------------------------------------
// 1. Same scenes, same rays: eye and eye + shadow rays per second.

struct RayScene {
    const char* file;
    uint32_t w, h;
};

Table table_rays(const Options& opt, const std::vector<RayScene>& scenes,
                 std::vector<Ratio>* ratios, Table* counts_table) {
    Table t;
    t.id = "rays_per_second";
    t.title = "1. Eye and eye + shadow rays per second: lmm simd vs Embree 3 (same rays)";
    t.header = {"scene", "image", "rays", "threads", "lmm ms", "Embree 1-ray ms",
                "Embree 16-packet ms", "lmm Mrays/s", "Embree 1-ray Mrays/s",
                "Embree 16-packet Mrays/s", "lmm / Embree 1-ray", "lmm / Embree 16-packet",
                "lmm / best Embree, CPU time", "target (lmm >= best Embree)"};
    counts_table->id = "ray_counts";
    counts_table->title = "1b. Ray counts of the same work (eye + shadow rays, 1 thread)";
    counts_table->header = {"scene", "eye rays", "lmm eye hits", "Embree eye hits",
                            "hits diff %", "lmm shadow rays", "Embree shadow rays",
                            "shadow diff %", "image RMSE lmm vs Embree 1-ray",
                            "image RMSE lmm vs Embree 16-packet (last sphere mode)"};
    const std::vector<int> threads = thread_counts();
    // Embree variants: trace mode x sphere mode (user-geometry spheres only where there are
    // spheres); each table cell shows the faster sphere mode.
    struct Variant {
        TraceMode trace;
        SphereMode spheres;
    };
    for (const RayScene& rs : scenes) {
        nff::NffScene full = load(rs.file, rs.w, rs.h);
        nff::NffScene dark = full;
        dark.lights.clear();  // eye rays only: no light, so no shadow ray
        const SceneDesc sd[2] = {dark.desc(), full.desc()};
        std::vector<Variant> variants;
        const std::vector<SphereMode> smodes =
            full.spheres.empty() ? std::vector<SphereMode>{SphereMode::builtin}
                                 : std::vector<SphereMode>{SphereMode::builtin, SphereMode::user};
        for (TraceMode tm : {TraceMode::single, TraceMode::packet16})
            for (SphereMode sm : smodes) variants.push_back({tm, sm});
        // es[workload][sphere mode]
        std::vector<std::unique_ptr<EmbreeScene>> es(4);
        for (int w = 0; w < 2; ++w)
            for (size_t m = 0; m < smodes.size(); ++m) {
                es[size_t(w) * 2 + m] = std::make_unique<EmbreeScene>();
                std::string error;
                if (!es[size_t(w) * 2 + m]->build(sd[w], &error, smodes[m]))
                    die("embree: " + error);
            }
        host::Prepared prep[2];
        prepare_or_die(sd[0], job(Method::rrta, Path::simd, 1), &prep[0]);
        prepare_or_die(sd[1], job(Method::rrta, Path::simd, 1), &prep[1]);
        const size_t per = 1 + variants.size();  // configs per (workload, threads)
        std::vector<uint64_t> rays(2 * threads.size() * per, 0);
        std::vector<Config> cfgs;
        host::Frame lmm_img;
        EmbreeFrame emb_img, emb_img_last;
        for (int w = 0; w < 2; ++w)
            for (size_t ti = 0; ti < threads.size(); ++ti) {
                const size_t base = (size_t(w) * threads.size() + ti) * per;
                const SceneDesc* scene = &sd[w];
                host::JobOptions lo = job(Method::rrta, Path::simd, threads[ti]);
                lo.max_depth = 1;
                const bool keep = w == 1 && ti == 0;
                const std::string what = std::string(w ? "eye+shadow" : "eye");
                cfgs.push_back({what + " lmm " + thread_label(threads[ti]),
                                [scene, p = &prep[w], lo, r = &rays[base], keep, &lmm_img]() {
                                    host::Frame f;
                                    const double c0 = process_cpu_ms();
                                    render_or_die(*scene, *p, lo, &f);
                                    const double cpu = process_cpu_ms() - c0;
                                    *r = f.stats.eye_rays + f.stats.shadow_rays;
                                    if (keep) lmm_img = f;
                                    return std::vector<double>{f.render_ms, cpu};
                                }});
                for (size_t v = 0; v < variants.size(); ++v) {
                    EmbreeRenderOptions eo;
                    eo.mode = variants[v].trace;
                    eo.threads = threads[ti];
                    eo.max_depth = 1;
                    const size_t m = variants[v].spheres == SphereMode::builtin ? 0 : 1;
                    const EmbreeScene* e = es[size_t(w) * 2 + m].get();
                    EmbreeFrame* keep_e =
                        !keep ? nullptr
                              : v == 0 ? &emb_img
                                       : v + 1 == variants.size() ? &emb_img_last : nullptr;
                    cfgs.push_back(
                        {what + " embree " + (eo.mode == TraceMode::single ? "1-ray" : "16-pkt") +
                             (m ? " user-sph " : " ") + thread_label(threads[ti]),
                         [e, scene, eo, r = &rays[base + 1 + v], keep_e]() {
                             EmbreeFrame f;
                             const double c0 = process_cpu_ms();
                             embree_render(*e, *scene, eo, &f);
                             const double cpu = process_cpu_ms() - c0;
                             *r = f.counts.eye_rays + f.counts.shadow_rays;
                             if (keep_e) *keep_e = f;
                             return std::vector<double>{f.render_ms, cpu};
                         }});
                }
            }
        const auto med = measure(std::string("rays ") + rs.file + " " + size_str(full), cfgs,
                                 opt.reps);
        for (int w = 0; w < 2; ++w)
            for (size_t ti = 0; ti < threads.size(); ++ti) {
                const size_t base = (size_t(w) * threads.size() + ti) * per;
                const double lmm_ms = med[base][0];
                const double lmm_mr = mrays(rays[base], lmm_ms);
                // The faster sphere mode of each trace mode.
                double ms[2] = {INFINITY, INFINITY}, mr[2] = {0, 0};
                double best_cpu_rate = 0;  // rays per CPU ms of the best Embree variant
                std::string how[2];
                for (size_t v = 0; v < variants.size(); ++v) {
                    const int k = variants[v].trace == TraceMode::single ? 0 : 1;
                    const double m = med[base + 1 + v][0];
                    best_cpu_rate = std::max(best_cpu_rate,
                                             double(rays[base + 1 + v]) / med[base + 1 + v][1]);
                    if (m < ms[k]) {
                        ms[k] = m, mr[k] = mrays(rays[base + 1 + v], m);
                        how[k] = smodes.size() < 2 ? ""
                                 : variants[v].spheres == SphereMode::user ? " (user sph.)"
                                                                           : " (builtin sph.)";
                    }
                }
                const double ratio = lmm_mr / std::max(mr[0], mr[1]);
                std::string target;
                if (w == 1)
                    target = ratio >= 1 ? "met (" + fmt("%.2f", ratio) + ")"
                                        : "missed: lmm " + fmt("%.2fx", 1 / ratio) + " slower";
                t.rows.push_back({rs.file, size_str(full), w ? "eye + shadow" : "eye",
                                  std::to_string(threads[ti]), fmt("%.1f", lmm_ms),
                                  fmt("%.1f", ms[0]) + how[0], fmt("%.1f", ms[1]) + how[1],
                                  fmt("%.2f", lmm_mr), fmt("%.2f", mr[0]), fmt("%.2f", mr[1]),
                                  fmt("%.2f", lmm_mr / mr[0]), fmt("%.2f", lmm_mr / mr[1]),
                                  fmt("%.2f", double(rays[base]) / med[base][1] / best_cpu_rate),
                                  target});
                if (w == 1)
                    ratios->push_back({std::string(rs.file).substr(0, std::strlen(rs.file) - 4) +
                                           " " + thread_label(threads[ti]),
                                       ratio, 1});
            }
        const RayStats& ls = lmm_img.stats;
        const EmbreeCounts& ec = emb_img.counts;
        const size_t pixels = size_t(full.camera.width) * full.camera.height;
        const img::ImageError e =
            img::compare_images(lmm_img.rgb.data(), emb_img.rgb.data(), pixels);
        const img::ImageError e_last =
            img::compare_images(lmm_img.rgb.data(), emb_img_last.rgb.data(), pixels);
        counts_table->rows.push_back(
            {rs.file, fmt_u(ls.eye_rays), fmt_u(ls.eye_hit_rays), fmt_u(ec.eye_hit_rays),
             fmt("%.3f", rel_diff_pct(ec.eye_hit_rays, ls.eye_hit_rays)), fmt_u(ls.shadow_rays),
             fmt_u(ec.shadow_rays), fmt("%.3f", rel_diff_pct(ec.shadow_rays, ls.shadow_rays)),
             fmt("%.2e", e.rmse), fmt("%.2e", e_last.rmse)});
    }
    t.notes = {
        "Work: one ray through each pixel centre (eye rays) and, for eye + shadow, one shadow ray "
        "per light per eye hit with n.l > 0 (SPEC 2), shaded (ambient + Phong) in both; no "
        "reflection or refraction rays (lmm RRTA with max_depth = 1, Embree renderer with the "
        "same rule). Eye only: the scene with its lights removed (ambient shading only). Rays "
        "= eye + shadow rays as each renderer counts them (table 1b), over the median render "
        "time (acceleration-structure build excluded on both sides: lmm grid, Embree BVH).",
        "Embree 1-ray: rtcIntersect1/rtcOccluded1 pixel by pixel; 16-packet: rtcIntersect16 over "
        "4x4 pixel tiles, then one rtcOccluded16 per light over the tile's shadow rays (coherent "
        "context flag). Scenes with spheres are run with Embree's built-in sphere primitive and "
        "with user-geometry spheres; each cell shows the faster. Threads: the same row-chunk "
        "pool (host::parallel_chunks, 4 rows) for both. Shadow rays through transmitting "
        "surfaces: occlusion filter (or user callback) multiplying T (docs/bench/peers.md).",
        "Ratios: lmm Mrays/s over Embree Mrays/s (> 1: lmm faster). CPU time: the same ratio "
        "with the median process CPU time (all threads) per frame instead of the wall clock, "
        "against the Embree variant with the most rays per CPU ms: robust to the machine's "
        "other load. Target: lmm >= the better Embree mode on eye + shadow rays, same threads."};
    return t;
}

// ---------------------------------------------------------------------------------------------
// 1c. Full Whitted frame (reflection and refraction, depth 5) on fig1.

Table table_whitted(const Options& opt, uint32_t W, uint32_t H, std::vector<Ratio>* ratios) {
    Table t;
    t.id = "whitted_frame";
    t.title = "1c. Full Whitted frame (max depth 5), fig1.nff " + std::to_string(W) + "x" +
              std::to_string(H) + ": lmm RRTA simd vs Embree";
    t.header = {"threads", "lmm ms", "Embree 1-ray ms", "Embree 16-packet eye ms",
                "lmm rays", "Embree rays", "lmm / best Embree (speed)"};
    const nff::NffScene nffs = load("fig1.nff", W, H);
    const SceneDesc sd = nffs.desc();
    EmbreeScene es;
    build_or_die(sd, &es);
    host::Prepared prep;
    prepare_or_die(sd, job(Method::rrta, Path::simd, 1), &prep);
    const std::vector<int> threads = thread_counts();
    std::vector<uint64_t> rays(threads.size() * 3);
    std::vector<Config> cfgs;
    for (size_t ti = 0; ti < threads.size(); ++ti) {
        const host::JobOptions lo = job(Method::rrta, Path::simd, threads[ti]);
        cfgs.push_back({"whitted lmm " + thread_label(threads[ti]),
                        [&sd, &prep, lo, r = &rays[ti * 3]]() {
                            host::Frame f;
                            render_or_die(sd, prep, lo, &f);
                            *r = total_rays(f.stats);
                            return std::vector<double>{f.render_ms};
                        }});
        for (int m = 0; m < 2; ++m) {
            EmbreeRenderOptions eo;
            eo.mode = m == 0 ? TraceMode::single : TraceMode::packet16;
            eo.threads = threads[ti];
            eo.max_depth = 5;
            cfgs.push_back({std::string("whitted embree ") + (m ? "16-pkt " : "1-ray ") +
                                thread_label(threads[ti]),
                            [&es, &sd, eo, r = &rays[ti * 3 + 1 + size_t(m)]]() {
                                EmbreeFrame f;
                                embree_render(es, sd, eo, &f);
                                *r = f.counts.total();
                                return std::vector<double>{f.render_ms};
                            }});
        }
    }
    const auto med = measure("whitted fig1", cfgs, opt.reps);
    for (size_t ti = 0; ti < threads.size(); ++ti) {
        const double l = med[ti * 3][0], e1 = med[ti * 3 + 1][0], e16 = med[ti * 3 + 2][0];
        const double ratio = std::min(e1, e16) / l;
        t.rows.push_back({std::to_string(threads[ti]), fmt("%.1f", l), fmt("%.1f", e1),
                          fmt("%.1f", e16), fmt_u(rays[ti * 3]), fmt_u(rays[ti * 3 + 2]),
                          fmt("%.2f", ratio)});
        ratios->push_back({"Whitted fig1 " + thread_label(threads[ti]), ratio, 2});
    }
    t.notes = {
        "Whitted per SPEC 2: reflection on Ks > 0 or T > 0, refraction on T > 0, depth 5, rays "
        "of weight 0 not traced, pixel centres. Embree 16-packet: eye rays and their shadow rays "
        "in packets, reflection/refraction subtrees one ray at a time (rtcIntersect1). Speed "
        "ratio = best Embree ms / lmm ms (> 1: lmm faster)."};
    return t;
}

// ---------------------------------------------------------------------------------------------
// 2. Soft shadows: Embree area-light sampling vs LMM at equal error.

struct SoftPoint {
    int n;
    double ms, rmse;  // ms: wall clock or CPU time, as the caller compares
};

/// Embree's time at error `e`, interpolating log time and log error linearly in log N between
/// the measured N (extrapolated past the ends: *where says which).
double time_at_error(const std::vector<SoftPoint>& pts, double e, std::string* where) {
    auto lerp = [](const SoftPoint& a, const SoftPoint& b, double e) {
        const double f = (std::log(e) - std::log(a.rmse)) / (std::log(b.rmse) - std::log(a.rmse));
        const double logn = std::log(double(a.n)) + f * (std::log(double(b.n)) - std::log(double(a.n)));
        const double fn = (logn - std::log(double(a.n))) / (std::log(double(b.n)) - std::log(double(a.n)));
        return std::exp(std::log(a.ms) + fn * (std::log(b.ms) - std::log(a.ms)));
    };
    if (e >= pts.front().rmse) {
        const std::string n = "N=" + std::to_string(pts.front().n);
        *where = "above the " + n + " error: " + n + " time";
        return pts.front().ms;
    }
    for (size_t i = 0; i + 1 < pts.size(); ++i)
        if (e <= pts[i].rmse && e >= pts[i + 1].rmse) {
            *where = "N " + std::to_string(pts[i].n) + "-" + std::to_string(pts[i + 1].n);
            return lerp(pts[i], pts[i + 1], e);
        }
    *where = "below N=" + std::to_string(pts.back().n) + " error: extrapolated";
    return lerp(pts[pts.size() - 2], pts.back(), e);
}

struct SoftResult {
    std::vector<float> truth, embree16, lmm_default;  // images for the side-by-side sheet
    double truths_rmse = 0;  // lmm's area-light image at the truth's N against the truth
    double lmm_best_ms = 0, lmm_best_rmse = 0;
};

Table table_soft(const Options& opt, uint32_t W, uint32_t H, float R, int truth_n,
                 std::vector<Ratio>* ratios, SoftResult* res, Table* lmm_table) {
    Table t;
    t.id = "soft_embree";
    t.title = "2a. Soft shadows by area-light sampling with Embree, fig1.nff " +
              std::to_string(W) + "x" + std::to_string(H) + ", light radius " + fmt("%.2g", R);
    t.header = {"N", "threads", "Embree 1-ray ms", "Embree 16-packet ms", "shadow rays",
                "RMSE vs truth", "PSNR dB", "lmm area-light ms", "lmm area-light RMSE",
                "lmm / Embree area-light speed"};
    const nff::NffScene nffs = load("fig1.nff", W, H);
    const SceneDesc sd = nffs.desc();
    EmbreeScene es;
    build_or_die(sd, &es);
    const int all = thread_counts().back();
    const size_t pixels = size_t(W) * H;
    // Ground truth: the same estimator with truth_n samples and another seed.
    {
        EmbreeRenderOptions eo;
        eo.threads = all;
        eo.area_samples = truth_n;
        eo.area_radius = R;
        eo.seed = 7777;
        EmbreeFrame f;
        std::fprintf(stderr, "soft shadows: ground truth, %d samples per point\n", truth_n);
        embree_render(es, sd, eo, &f);
        res->truth = f.rgb;
        std::string err;
        img::write_png(opt.out + "/soft_truth.png", int(W), int(H), f.rgb.data(), &err);
        img::write_pfm(opt.out + "/soft_truth.pfm", int(W), int(H), f.rgb.data(), &err);
    }
    // Cross-check: lmm's own area-light sampling (section 1; golden-ratio lattice per point)
    // with as many samples, against this truth.
    {
        host::JobOptions lo = job(Method::rrta, Path::simd, all);
        lo.max_depth = 1, lo.light_radius = R, lo.light_samples = uint32_t(truth_n);
        host::Prepared p;
        prepare_or_die(sd, lo, &p);
        host::Frame f;
        std::fprintf(stderr, "soft shadows: lmm area-light truth, %d samples per point\n", truth_n);
        render_or_die(sd, p, lo, &f);
        res->truths_rmse = img::compare_images(f.rgb.data(), res->truth.data(), pixels).rmse;
    }
    const std::vector<int> ns =
        opt.quick ? std::vector<int>{1, 4, 16, 64} : std::vector<int>{1, 4, 16, 64, 256};
    std::vector<double> rmse(ns.size()), psnr(ns.size());
    std::vector<uint64_t> srays(ns.size());
    std::vector<Config> cfgs;
    for (size_t i = 0; i < ns.size(); ++i)
        for (int m = 0; m < 2; ++m) {
            EmbreeRenderOptions eo;
            eo.mode = m == 0 ? TraceMode::single : TraceMode::packet16;
            eo.threads = all;
            eo.area_samples = ns[i];
            eo.area_radius = R;
            eo.seed = 1;
            cfgs.push_back({"soft embree N=" + std::to_string(ns[i]) + (m ? " 16-pkt" : " 1-ray"),
                            [&, eo, i, m]() {
                                EmbreeFrame f;
                                const double c0 = process_cpu_ms();
                                embree_render(es, sd, eo, &f);
                                const double cpu = process_cpu_ms() - c0;
                                if (m == 1) {
                                    const img::ImageError e = img::compare_images(
                                        f.rgb.data(), res->truth.data(), pixels);
                                    rmse[i] = e.rmse, psnr[i] = e.psnr_db;
                                    srays[i] = f.counts.shadow_rays;
                                    if (ns[i] == 16) {
                                        res->embree16 = f.rgb;
                                        std::string err;
                                        img::write_png(opt.out + "/soft_embree_n16.png", int(W),
                                                       int(H), f.rgb.data(), &err);
                                    }
                                }
                                return std::vector<double>{f.render_ms, cpu};
                            }});
        }
    // LMM over a small (h, kI) set: frame = light-mesh build + render, all threads.
    std::vector<std::pair<float, float>> hk;
    for (float h : opt.quick ? std::vector<float>{0.15f, 0.3f}
                             : std::vector<float>{0.05f, 0.1f, 0.15f, 0.3f})
        for (float ki : opt.quick ? std::vector<float>{1, 2} : std::vector<float>{1, 2, 3})
            hk.push_back({h, ki});
    std::vector<double> lmm_rmse(hk.size()), lmm_psnr(hk.size());
    for (size_t i = 0; i < hk.size(); ++i) {
        host::JobOptions lo = job(Method::lmm, Path::simd, all);
        lo.h = hk[i].first, lo.ki = hk[i].second, lo.max_depth = 1;
        cfgs.push_back({"soft lmm h=" + fmt("%.2f", double(lo.h)) + " kI=" + fmt("%.0f", double(lo.ki)),
                        [&, lo, i]() {
                            host::Prepared p;
                            const double c0 = process_cpu_ms();
                            prepare_or_die(sd, lo, &p);
                            host::Frame f;
                            render_or_die(sd, p, lo, &f);
                            const double cpu = process_cpu_ms() - c0;
                            const img::ImageError e =
                                img::compare_images(f.rgb.data(), res->truth.data(), pixels);
                            lmm_rmse[i] = e.rmse, lmm_psnr[i] = e.psnr_db;
                            if (lo.h == 0.15f && lo.ki == 2.0f) {
                                res->lmm_default = f.rgb;
                                std::string err;
                                img::write_png(opt.out + "/soft_lmm_h0.15_k2.png", int(W), int(H),
                                               f.rgb.data(), &err);
                            }
                            const double build = p.mesh_init_ms + p.mesh_compute_ms;
                            // cpu includes the grid build (small: 2 % of the frame here).
                            return std::vector<double>{build, f.render_ms, build + f.render_ms,
                                                       cpu};
                        }});
    }
    // lmm's area-light sampling at the same N (section 1's kernel), for a rays/s comparison of
    // incoherent shadow rays: same scene, same threads, same sample counts.
    std::vector<double> al_rmse(ns.size());
    const size_t al_base = cfgs.size();
    for (size_t i = 0; i < ns.size(); ++i) {
        host::JobOptions lo = job(Method::rrta, Path::simd, all);
        lo.max_depth = 1, lo.light_radius = R, lo.light_samples = uint32_t(ns[i]);
        cfgs.push_back({"soft lmm area-light N=" + std::to_string(ns[i]), [&, lo, i]() {
                            host::Prepared p;
                            prepare_or_die(sd, lo, &p);  // grid only; excluded from the time
                            host::Frame f;
                            const double c0 = process_cpu_ms();
                            render_or_die(sd, p, lo, &f);
                            const double cpu = process_cpu_ms() - c0;
                            al_rmse[i] = img::compare_images(f.rgb.data(), res->truth.data(),
                                                             pixels).rmse;
                            return std::vector<double>{f.render_ms, cpu};
                        }});
    }
    const auto med = measure("soft shadows fig1", cfgs, std::max(3, opt.reps));
    std::vector<SoftPoint> best, best_cpu;  // the faster Embree mode per N
    for (size_t i = 0; i < ns.size(); ++i) {
        const double e1 = med[2 * i][0], e16 = med[2 * i + 1][0];
        best.push_back({ns[i], std::min(e1, e16), rmse[i]});
        best_cpu.push_back({ns[i], std::min(med[2 * i][1], med[2 * i + 1][1]), rmse[i]});
        const double al = med[al_base + i][0];
        t.rows.push_back({std::to_string(ns[i]), std::to_string(all), fmt("%.1f", e1),
                          fmt("%.1f", e16), fmt_u(srays[i]), fmt("%.5f", rmse[i]),
                          fmt("%.2f", psnr[i]), fmt("%.1f", al), fmt("%.5f", al_rmse[i]),
                          fmt("%.2f", std::min(e1, e16) / al)});
        if (ns[i] == 64)
            ratios->push_back({"area light N=64", std::min(e1, e16) / al, 3});
    }
    t.notes = {
        "Ground truth: this Embree renderer with " + std::to_string(truth_n) +
            " stratified samples per point and light (another seed). Direct light only (eye rays "
            "+ shadow rays, max_depth = 1) in every image of this section, so pixels compare one "
            "for one. Sampling: tests/bench/peers/embree_render.h (uniform in the cone the light "
            "sphere subtends, n x n strata, N = n^2; V_R = mean of the product of T along each "
            "sample ray; Omega and the n.l > 0 test from the centre). RMSE over all channels of "
            "the linear image (SPEC 5). Both modes compute the same image; its error is listed "
            "once.",
        "lmm area-light: lmm's own sampling (RenderParams::light_radius/light_samples, section "
        "1: golden-ratio lattice over the same cone, shifted per point; samples below the "
        "tangent plane count as blocked), simd path, RRTA max_depth = 1, same threads; time = "
        "render (grid build excluded). Its image with " + std::to_string(truth_n) +
            " samples differs from this truth by RMSE " + fmt("%.5f", res->truths_rmse) +
            " (two estimators of the same V_R). Speed = faster Embree mode ms / lmm ms."};

    lmm_table->id = "soft_lmm";
    lmm_table->title = "2b. LMM soft shadows vs the same truth, and Embree's time at equal error";
    lmm_table->header = {"h", "kI", "build ms", "render ms", "frame ms", "RMSE vs truth",
                         "PSNR dB", "Embree ms at equal RMSE", "where", "lmm / Embree speed",
                         "lmm / Embree, CPU time", "target (>= 10)"};
    double best_ratio = 0;
    for (size_t i = 0; i < hk.size(); ++i) {
        const auto& m = med[2 * ns.size() + i];
        std::string where;
        const double emb = time_at_error(best, lmm_rmse[i], &where);
        const double ratio = emb / m[2];
        std::string where_cpu;
        const double ratio_cpu = time_at_error(best_cpu, lmm_rmse[i], &where_cpu) / m[3];
        if (ratio > best_ratio) {
            best_ratio = ratio;
            res->lmm_best_ms = m[2], res->lmm_best_rmse = lmm_rmse[i];
        }
        lmm_table->rows.push_back(
            {fmt("%.2f", double(hk[i].first)), fmt("%.0f", double(hk[i].second)),
             fmt("%.1f", m[0]), fmt("%.1f", m[1]), fmt("%.1f", m[2]), fmt("%.5f", lmm_rmse[i]),
             fmt("%.2f", lmm_psnr[i]), fmt("%.1f", emb), where, fmt("%.2f", ratio),
             fmt("%.2f", ratio_cpu),
             ratio >= 10 ? "met" : "missed by " + fmt("%.1fx", 10 / ratio)});
    }
    ratios->push_back({"LMM, equal error", best_ratio, 3});
    lmm_table->notes = {
        "LMM: lmm simd path, max_depth = 1, all threads; frame = light_mesh_init + "
        "light_mesh_compute + render (grid build excluded, as on the Embree side the BVH "
        "build). Embree ms at equal RMSE: the faster Embree mode per N, log time and log RMSE "
        "interpolated linearly in log N between the two N whose errors bracket lmm's. lmm / "
        "Embree speed = that time over lmm's frame time (> 1: lmm faster); CPU time: the same "
        "with process CPU times (all threads; lmm's includes its grid build)."};
    return t;
}

// ---------------------------------------------------------------------------------------------
// 3. POV-Ray with an area light.

Table table_pov(const Options& opt, uint32_t W, uint32_t H, float R, const SoftResult& soft,
                 std::vector<Ratio>* ratios) {
    Table t;
    t.id = "povray";
    t.title = "3. POV-Ray 3.7 area_light (adaptive 1, no jitter) vs LMM, fig1.nff " +
              std::to_string(W) + "x" + std::to_string(H) + ", light radius " + fmt("%.2g", R);
    t.header = {"area_light grid", "threads", "POV-Ray wall ms", "POV-Ray own ms",
                "POV RMSE vs truth", "lmm frame ms (best h,kI)", "lmm RMSE vs truth",
                "lmm / POV-Ray speed (own ms)"};
    const nff::NffScene nffs = load("fig1.nff", W, H);
    const SceneDesc sd = nffs.desc();
    const int all = thread_counts().back();
    struct Run {
        int grid, threads;
    };
    // The setting (8x8) on 1 and all threads; smaller grids (less time, more error) on
    // all threads for POV's own error-vs-time curve.
    std::vector<Run> runs;
    for (int th : thread_counts()) runs.push_back({8, th});
    for (int g : {2, 4}) runs.push_back({g, all});
    std::vector<std::string> pov(runs.size()), ppm(runs.size());
    std::string err;
    for (size_t i = 0; i < runs.size(); ++i) {
        PovOptions po;
        po.light_radius = R;
        po.area_grid = runs[i].grid;
        po.max_trace_level = 1;
        pov[i] = opt.out + "/fig1_area" + std::to_string(runs[i].grid) + ".pov";
        ppm[i] = opt.out + "/fig1_area" + std::to_string(runs[i].grid) + "_pov.ppm";
        if (!write_pov(sd, po, pov[i], &err)) die(err);
    }
    std::vector<Config> cfgs;
    for (size_t i = 0; i < runs.size(); ++i)
        cfgs.push_back({"povray " + std::to_string(runs[i].grid) + "x" +
                            std::to_string(runs[i].grid) + " " + thread_label(runs[i].threads),
                        [&, i]() {
                            double wall = 0, own = 0;
                            std::string e;
                            if (!run_povray(pov[i], ppm[i], int(W), int(H), runs[i].threads,
                                            &wall, &own, &e))
                                die(e);
                            return std::vector<double>{wall, own};
                        }});
    const auto med = measure("povray fig1", cfgs, std::max(3, opt.reps - 2));
    // POV's PPM is clamped to [0, 1]: compare with the truth clamped alike.
    std::vector<float> truth = soft.truth;
    for (float& v : truth) v = std::min(1.0f, std::max(0.0f, v));
    std::vector<SoftPoint> curve;  // all threads, by grid
    for (size_t i = 0; i < runs.size(); ++i) {
        int pw = 0, ph = 0;
        std::vector<float> img_pov;
        if (!read_ppm(ppm[i], &pw, &ph, &img_pov, &err)) die(err);
        if (pw != int(W) || ph != int(H)) die("povray image has the wrong size");
        if (runs[i].grid == 8 && runs[i].threads == all) {
            img::write_png(opt.out + "/soft_pov.png", pw, ph, img_pov.data(), &err);
            // truth | Embree N = 16 / LMM h = 0.15, kI = 2 | POV-Ray 8x8
            std::vector<img::ImageView> views = {{int(W), int(H), soft.truth.data()},
                                                 {int(W), int(H), soft.embree16.data()}};
            if (!soft.lmm_default.empty())
                views.push_back({int(W), int(H), soft.lmm_default.data()});
            views.push_back({int(W), int(H), img_pov.data()});
            if (!img::write_side_by_side(opt.out + "/soft_sheet.png", views, 2, 4,
                                         {1.0f, 1.0f, 1.0f}, &err))
                std::fprintf(stderr, "lmm-peers: %s\n", err.c_str());
        }
        const img::ImageError e = img::compare_images(img_pov.data(), truth.data(), size_t(W) * H);
        const double ratio = med[i][1] / soft.lmm_best_ms;
        t.rows.push_back({std::to_string(runs[i].grid) + "x" + std::to_string(runs[i].grid),
                          std::to_string(runs[i].threads), fmt("%.1f", med[i][0]),
                          fmt("%.1f", med[i][1]), fmt("%.5f", e.rmse),
                          fmt("%.1f", soft.lmm_best_ms),
                          fmt("%.5f", soft.lmm_best_rmse), fmt("%.2f", ratio)});
        if (runs[i].grid == 8)
            ratios->push_back({"LMM vs 8x8 " + thread_label(runs[i].threads), ratio, 4});
        if (runs[i].threads == all)
            curve.push_back({runs[i].grid * runs[i].grid, med[i][1], e.rmse});
    }
    std::sort(curve.begin(), curve.end(), [](const SoftPoint& a, const SoftPoint& b) { return a.n < b.n; });
    std::string where;
    const double at = time_at_error(curve, soft.lmm_best_rmse, &where);
    t.rows.push_back({"at lmm's RMSE", std::to_string(all), "", fmt("%.1f", at),
                      fmt("%.5f", soft.lmm_best_rmse) + " (" + where + ")",
                      fmt("%.1f", soft.lmm_best_ms), fmt("%.5f", soft.lmm_best_rmse),
                      fmt("%.2f", at / soft.lmm_best_ms)});
    ratios->push_back({"LMM, equal error ", at / soft.lmm_best_ms, 4});
    t.notes = {
        "Images: soft_sheet.png = truth, Embree N = 16 (top); LMM h = 0.15, kI = 2, POV-Ray "
        "8x8 (bottom).",
        "POV-Ray: scene generated from the NFF data (" + opt.out + "/fig1_area*.pov; mapping "
        "in tests/bench/peers/pov_scene.h), max_trace_level 1 (direct light, like the truth), "
        "+A off, 16-bit linear PPM. Wall ms: the whole povray process; own ms: POV-Ray's "
        "reported parse + bounding + trace time (no start-up, no image output), used for the "
        "ratios. RMSE against the Embree truth clamped "
        "to [0, 1]. 'at lmm's RMSE': POV own time interpolated over the grids as in table 2b "
        "(N = grid^2; adaptive sampling shoots fewer rays where the grid corners agree). lmm: "
        "table 2b's best (h, kI) by speed ratio, all threads. lmm / POV-Ray speed = POV own ms / "
        "lmm ms (> 1: lmm faster)."};
    return t;
}

// ---------------------------------------------------------------------------------------------

/// Draws tests/bench/plots/<script> into opt.out (gnuplot from Debian's gnuplot-nox).
void plot(const Options& opt, const char* script) {
    const char* src = std::getenv("LMM_SOURCE_DIR");
    const std::string gp = std::string(src && *src ? src : ".") + "/tests/bench/plots/" + script;
    const std::string cmd = "gnuplot -e \"dir='" + opt.out + "'\" '" + gp + "'";
    if (std::system(cmd.c_str()) != 0)
        std::fprintf(stderr, "lmm-peers: chart not drawn (%s failed; is gnuplot installed?)\n",
                     cmd.c_str());
}

void write_ratio_chart(const Options& opt, const std::vector<Ratio>& ratios, Table* t) {
    t->id = "ratios";
    t->title = "Summary: lmm speed / peer speed (> 1: lmm faster)";
    t->header = {"comparison", "lmm / peer"};
    const std::string dat = opt.out + "/ratios.dat";
    FILE* f = std::fopen(dat.c_str(), "w");
    if (!f) die("cannot write " + dat);
    for (const Ratio& r : ratios) {
        t->rows.push_back({r.label, fmt("%.2f", r.value)});
        std::fprintf(f, "\"%s\" %.4f %d\n", r.label.c_str(), r.value, r.group);
    }
    std::fclose(f);
    t->notes = {"Scene rows: eye + shadow rays, lmm Mrays/s over the better Embree mode (table "
                "1). Whitted: best Embree frame ms over lmm ms (table 1c). Area light N=64: "
                "Embree's faster mode ms over lmm's area-light kernel ms at 64 samples (table "
                "2a). LMM, equal error: Embree ms at LMM's RMSE over LMM's frame ms (table 2b, "
                "best h, kI). LMM vs 8x8 / equal error: POV-Ray's own ms (8x8 grid / cheapest "
                "grid) over LMM's frame ms (table 3). Chart: ratios.png "
                "(tests/bench/plots/peers_ratios.gp)."};
}

}  // namespace

int main(int argc, char** argv) {
    set_program_name("lmm-peers");
    Options opt;
    CommonArgs args;
    const int rc = parse_args(argc, argv, usage, &args, [&](int argc_, char** argv_, int* i) {
        if (std::string(argv_[*i]) != "--scene") return ArgStatus::unknown;
        if (*i + 1 >= argc_) {
            std::fprintf(stderr, "lmm-peers: --scene needs a file name\n");
            return ArgStatus::bad;
        }
        opt.scene = argv_[++*i];
        return ArgStatus::taken;
    });
    if (rc >= 0) return rc;
    opt.quick = args.quick;
    if (!args.dir.empty()) opt.out = args.dir;
    if (args.reps) opt.reps = args.reps;
    else if (opt.quick) opt.reps = 3;
    if (!ensure_dir(opt.out)) return 1;
    print_machine("lmm-peers: lmm against Embree 3 and POV-Ray", opt.reps, opt.quick);
    {
        EmbreeScene probe;
        const nff::NffScene s = load("fig1.nff");
        build_or_die(s.desc(), &probe);
        std::printf("Embree %s, native 16-wide packets: %s.\n\n", RTC_VERSION_STRING,
                    probe.native_ray16 ? "yes" : "no");
    }
    std::vector<Ratio> ratios;
    std::vector<Table> tables;
    auto emit = [&](const Table& t) {
        print_markdown(t);
        write_csv(opt.out, t);
    };
    const std::vector<RayScene> scenes =
        opt.quick ? std::vector<RayScene>{{"fig1.nff", 320, 240}, {"balls.nff", 256, 256}}
                  : std::vector<RayScene>{{"fig1.nff", 640, 480},
                                          {"fig5.nff", 640, 480},
                                          {"balls.nff", 512, 512},
                                          {"tetra.nff", 512, 512},
                                          {"gears.nff", 512, 512}};
    Table counts;
    if (!opt.scene.empty()) {
        const nff::NffScene s = load(opt.scene);
        emit(table_rays(opt, {{opt.scene.c_str(), s.camera.width, s.camera.height}}, &ratios,
                        &counts));
        emit(counts);
        return 0;
    }
    const Table rays = table_rays(opt, scenes, &ratios, &counts);
    emit(rays);
    emit(counts);
    const uint32_t W = opt.quick ? 320 : 640, H = opt.quick ? 240 : 480;
    emit(table_whitted(opt, W, H, &ratios));
    const float R = 0.5f;
    SoftResult soft;
    Table lmm_soft;
    const Table soft_t = table_soft(opt, W, H, R, opt.quick ? 256 : 1024, &ratios, &soft, &lmm_soft);
    emit(soft_t);
    emit(lmm_soft);
    emit(table_pov(opt, W, H, R, soft, &ratios));
    Table summary;
    write_ratio_chart(opt, ratios, &summary);
    emit(summary);
    plot(opt, "peers_ratios.gp");
    plot(opt, "peers_soft.gp");
    return 0;
}
