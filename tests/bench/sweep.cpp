// lmm-sweep: speed against accuracy (issue 3, section 1). Three studies, each a Markdown
// section on stdout, CSV files and PNG charts (gnuplot, tests/bench/plots/) in --csv DIR:
//   a. LMM error against the RRTA image vs frame time over a grid of (h, kI), on fig1.nff and
//      fig5.nff: light-mesh build, render and both; the Pareto front and the paper's settings.
//   b. Soft shadows against the real thing: ground truth = RRTA with spherical area lights of
//      radius R sampled with 1024 shadow rays per point; for each R the (h, kI) closest to it,
//      LMM's error-vs-time curve beside area-light sampling with N = 1 ... 256, and the time
//      ratio at equal error.
//   c. Precision: each path (reference double, simd float) against the reference path.
// Timings use 1 thread and are medians over --reps alternating repetitions (bench_util
// measure()); ground truths are rendered once on all cores and not timed.
//
//   lmm-sweep [--quick] [--reps N] [--csv DIR]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "bench_util.h"
#include "image_metrics.h"

namespace {

using namespace lmm;
using namespace lmm::bench;

const char* usage =
    "usage: lmm-sweep [--quick] [--reps N] [--csv DIR]\n"
    "  --quick    320x240, fewer (h, kI) values, radii and samples: a check in under a minute\n"
    "  --reps N   timed repetitions per configuration, median reported (default 5, --quick 3)\n"
    "  --csv DIR  write CSV files and PNG charts (gnuplot) into DIR\n"
    "Scenes come from $LMM_SOURCE_DIR/demo/scenes/ (default: ./demo/scenes/).\n";

struct Settings {
    bool quick = false;
    int reps = 3;
    std::string dir;  // CSV and charts; empty: Markdown only
    uint32_t width = 640, height = 480;
    std::vector<float> hs, kis, radii;
    std::vector<uint32_t> samples;  // area-light N of the comparison
    uint32_t truth_samples = 1024;
};

int all_threads() {
    const unsigned hw = std::thread::hardware_concurrency();
    return hw ? int(hw) : 1;
}

img::ImageError error_of(const std::vector<float>& a, const std::vector<float>& b) {
    return img::compare_images(a.data(), b.data(), a.size() / 3);
}

bool is_paper(float h, float ki) {
    return ki == 2.0f && (h == 0.05f || h == 0.15f || h == 0.3f);
}

std::string psnr_str(double db) { return std::isfinite(db) ? fmt("%.2f", db) : "inf"; }

// --- a. LMM error vs time --------------------------------------------------------------------

struct LmmPoint {
    float h = 0, ki = 0;
    double build_ms = 0, render_ms = 0, frame_ms = 0;
    img::ImageError vs_rrta;
    std::vector<img::ImageError> vs_truth;  // per radius (fig1 only)
    double mean_m = 0, fallback_share = 0;
    size_t mesh_bytes = 0;
    bool pareto = false;
    bool measured = false;  // errors taken (on the first run)
};

struct SceneSweep {
    std::string scene;
    double rrta_ms = 0;
    std::vector<LmmPoint> points;
};

/// Marks the points no other point beats in both frame time and RMSE against `err`.
template <class Err>
void mark_pareto(std::vector<LmmPoint>& pts, Err err, std::vector<bool>* out) {
    std::vector<size_t> order(pts.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](size_t a, size_t b) { return pts[a].frame_ms < pts[b].frame_ms; });
    out->assign(pts.size(), false);
    double best = INFINITY;
    for (size_t i : order)
        if (err(pts[i]) < best) best = err(pts[i]), (*out)[i] = true;
}

SceneSweep sweep_scene(const Settings& st, const std::string& name,
                       const std::vector<std::vector<float>>& truths) {
    SceneSweep out;
    out.scene = name;
    const nff::NffScene nffs = load(name, st.width, st.height);
    const SceneDesc scene = nffs.desc();
    host::Prepared rrta_prep;
    const host::JobOptions ro = job(Method::rrta, Path::simd, 1);
    prepare_or_die(scene, ro, &rrta_prep);
    host::Frame rrta;
    render_or_die(scene, rrta_prep, ro, &rrta);
    const std::vector<float> rrta_rgb = rrta.rgb;

    for (float ki : st.kis)
        for (float h : st.hs) {
            LmmPoint p;
            p.h = h, p.ki = ki;
            out.points.push_back(p);
        }
    std::vector<Config> cfgs;
    cfgs.push_back({"RRTA render", [&]() {
                        host::Frame f;
                        render_or_die(scene, rrta_prep, ro, &f);
                        return std::vector<double>{0.0, f.render_ms};
                    }});
    for (LmmPoint& p : out.points) {
        host::JobOptions o = job(Method::lmm, Path::simd, 1);
        o.h = p.h, o.ki = p.ki;
        LmmPoint* pp = &p;
        cfgs.push_back({"h " + fmt("%.3g", p.h) + " kI " + fmt("%.2g", p.ki),
                        [&scene, &rrta_rgb, &truths, o, pp]() {
                            host::Prepared prep;
                            host::Frame f;
                            prepare_or_die(scene, o, &prep);
                            render_or_die(scene, prep, o, &f);
                            if (!pp->measured) {
                                pp->measured = true;
                                pp->vs_rrta = error_of(f.rgb, rrta_rgb);
                                for (const std::vector<float>& t : truths)
                                    pp->vs_truth.push_back(error_of(f.rgb, t));
                                const RayStats& s = f.stats;
                                pp->mean_m = s.lmm_full_points ? double(s.lmm_nodes) /
                                                                     double(s.lmm_full_points)
                                                               : 0;
                                pp->fallback_share =
                                    s.lmm_points ? double(s.lmm_fallbacks) / double(s.lmm_points)
                                                 : 0;
                                pp->mesh_bytes = prep.mesh.bytes;
                            }
                            return std::vector<double>{prep.mesh_init_ms + prep.mesh_compute_ms,
                                                       f.render_ms};
                        }});
    }
    const auto med = measure("sweep " + name + " " + size_str(nffs) + ", " +
                                 std::to_string(cfgs.size()) + " configurations, 1 thread",
                             cfgs, st.reps);
    out.rrta_ms = med[0][1];
    for (size_t i = 0; i < out.points.size(); ++i) {
        LmmPoint& p = out.points[i];
        p.build_ms = med[i + 1][0], p.render_ms = med[i + 1][1];
        p.frame_ms = p.build_ms + p.render_ms;
    }
    std::vector<bool> front;
    mark_pareto(out.points, [](const LmmPoint& p) { return p.vs_rrta.rmse; }, &front);
    for (size_t i = 0; i < front.size(); ++i) out.points[i].pareto = front[i];
    return out;
}

Table sweep_table(const Settings& st, const SceneSweep& s, int section) {
    Table t;
    t.id = "lmm_sweep_" + s.scene.substr(0, s.scene.find('.'));
    t.title = std::to_string(section) + ". LMM error against RRTA vs frame time, " + s.scene +
              " " + std::to_string(st.width) + "x" + std::to_string(st.height) +
              ", simd path, 1 thread";
    t.header = {"h",          "kI",          "build ms", "render ms",   "frame ms",
                "RMSE",       "PSNR dB",     "max abs",  "bad pixels %", "mean m",
                "fallback %", "mesh KiB",    "pareto",   "paper"};
    for (const LmmPoint& p : s.points)
        t.rows.push_back({fmt("%.3g", p.h), fmt("%.3g", p.ki), fmt("%.2f", p.build_ms),
                          fmt("%.2f", p.render_ms), fmt("%.2f", p.frame_ms),
                          fmt("%.6f", p.vs_rrta.rmse), psnr_str(p.vs_rrta.psnr_db),
                          fmt("%.4f", p.vs_rrta.max_abs),
                          fmt("%.3f", 100 * p.vs_rrta.bad_pixel_share), fmt("%.2f", p.mean_m),
                          fmt("%.3f", 100 * p.fallback_share),
                          fmt("%.1f", double(p.mesh_bytes) / 1024.0), p.pareto ? "1" : "0",
                          is_paper(p.h, p.ki) ? "1" : "0"});
    return t;
}

/// The Markdown view of a sweep: the Pareto front and the paper's settings only (the CSV has
/// every point).
Table sweep_summary(const Settings& st, const SceneSweep& s, int section) {
    Table t;
    t.id = "lmm_sweep_front_" + s.scene.substr(0, s.scene.find('.'));
    t.title = std::to_string(section) + ". LMM error against RRTA vs frame time, " + s.scene +
              " " + std::to_string(st.width) + "x" + std::to_string(st.height) +
              ": Pareto front and paper settings";
    t.header = {"h", "kI", "build ms", "render ms", "frame ms", "frame / RRTA", "RMSE",
                "PSNR dB", "bad pixels %", "m = 0 fallback %", "on front", "paper setting"};
    std::vector<const LmmPoint*> rows;
    for (const LmmPoint& p : s.points)
        if (p.pareto || is_paper(p.h, p.ki)) rows.push_back(&p);
    std::sort(rows.begin(), rows.end(),
              [](const LmmPoint* a, const LmmPoint* b) { return a->frame_ms < b->frame_ms; });
    for (const LmmPoint* p : rows)
        t.rows.push_back({fmt("%.3g", p->h), fmt("%.3g", p->ki), fmt("%.1f", p->build_ms),
                          fmt("%.1f", p->render_ms), fmt("%.1f", p->frame_ms),
                          fmt("%.2f", p->frame_ms / s.rrta_ms), fmt("%.5f", p->vs_rrta.rmse),
                          psnr_str(p->vs_rrta.psnr_db),
                          fmt("%.2f", 100 * p->vs_rrta.bad_pixel_share),
                          fmt("%.1f", 100 * p->fallback_share), p->pareto ? "yes" : "",
                          is_paper(p->h, p->ki) ? "yes" : ""});
    std::string hs, kis;
    for (float h : st.hs) hs += (hs.empty() ? "" : ", ") + fmt("%.3g", h);
    for (float k : st.kis) kis += (kis.empty() ? "" : ", ") + fmt("%.3g", k);
    t.notes = {"Swept h = " + hs + " and kI = " + kis + ": " + std::to_string(s.points.size()) +
                   " settings, every one in lmm_sweep_" + s.scene.substr(0, s.scene.find('.')) +
                   ".csv. Frame = light-mesh build (init + compute) + render; "
                   "the grid build is excluded (RRTA needs it too). RRTA render on the same "
                   "thread: " + fmt("%.1f", s.rrta_ms) + " ms. Error: SPEC section 5 measures "
                   "of the LMM image against the RRTA image (simd path both). On the front: "
                   "no other setting is both faster and closer to RRTA. m = 0 fallback: share of "
                   "the shaded points with no usable node, which take RRTA's shadow rays "
                   "(SPEC section 3); where it is large the setting is mostly RRTA, not "
                   "interpolation."};
    return t;
}

// --- b. Soft shadows vs area-light sampling --------------------------------------------------

struct AreaPoint {
    uint32_t n = 0;
    double render_ms = 0;
    img::ImageError err;
    bool measured = false;  // error taken (on the first run)
};

struct SoftStudy {
    float radius = 0;
    size_t best = 0;                 // index into the fig1 sweep
    std::vector<size_t> curve;       // sweep points at the best kI, by h
    std::vector<AreaPoint> area;
    double truth_ms = 0;             // all threads, for the record
};

std::vector<float> render_truth(const Settings& st, const SceneDesc& scene, float radius,
                                double* ms) {
    host::JobOptions o = job(Method::rrta, Path::simd, all_threads());
    o.light_radius = radius, o.light_samples = st.truth_samples;
    host::Prepared prep;
    prepare_or_die(scene, o, &prep);
    host::Frame f;
    std::fprintf(stderr, "ground truth R = %.2f, N = %u, %d threads ...", double(radius),
                 st.truth_samples, o.threads);
    std::fflush(stderr);
    render_or_die(scene, prep, o, &f);
    std::fprintf(stderr, " %.0f ms\n", f.render_ms);
    *ms = f.render_ms;
    return f.rgb;
}

std::vector<AreaPoint> area_curve(const Settings& st, const SceneDesc& scene, float radius,
                                  const std::vector<float>& truth) {
    host::Prepared prep;
    prepare_or_die(scene, job(Method::rrta, Path::simd, 1), &prep);
    std::vector<AreaPoint> pts(st.samples.size());
    std::vector<Config> cfgs;
    for (size_t i = 0; i < st.samples.size(); ++i) {
        host::JobOptions o = job(Method::rrta, Path::simd, 1);
        o.light_radius = radius, o.light_samples = st.samples[i];
        AreaPoint* p = &pts[i];
        p->n = st.samples[i];
        cfgs.push_back({"area N " + std::to_string(p->n), [&scene, &prep, &truth, o, p]() {
                            host::Frame f;
                            render_or_die(scene, prep, o, &f);
                            if (!p->measured) p->measured = true, p->err = error_of(f.rgb, truth);
                            return std::vector<double>{f.render_ms};
                        }});
    }
    const auto med = measure("area-light sampling R = " + fmt("%.2f", radius) + ", 1 thread",
                             cfgs, st.reps);
    for (size_t i = 0; i < pts.size(); ++i) pts[i].render_ms = med[i][0];
    return pts;
}

/// Area-light render time at which its error equals `e`: log-log interpolation of error
/// against N and of time against N between the neighbouring sample counts. *bound is 0 when
/// interpolated, -1 when every N is closer (the time of N = 1 is returned: an upper bound),
/// +1 when no N is as close (the time of the largest N: a lower bound).
double area_time_at_error(const std::vector<AreaPoint>& a, double e, int* bound) {
    if (e >= a.front().err.rmse) return *bound = -1, a.front().render_ms;
    for (size_t i = 0; i + 1 < a.size(); ++i) {
        const double e0 = a[i].err.rmse, e1 = a[i + 1].err.rmse;
        if (e <= e0 && e >= e1 && e0 > e1) {
            const double s = (std::log(e) - std::log(e0)) / (std::log(e1) - std::log(e0));
            const double t0 = std::log(a[i].render_ms), t1 = std::log(a[i + 1].render_ms);
            *bound = 0;
            return std::exp(t0 + s * (t1 - t0));
        }
    }
    return *bound = 1, a.back().render_ms;
}

std::string ratio_str(double area_ms, double lmm_ms, int bound) {
    const std::string r = fmt("%.2f", area_ms / lmm_ms);
    return bound == 0 ? r : bound < 0 ? "<= " + r : ">= " + r;
}

// --- c. Precision ----------------------------------------------------------------------------

struct PathPoint {
    std::string method, path;
    double build_ms = 0, render_ms = 0;
    img::ImageError err;  // against the reference path of the same method
};

std::vector<PathPoint> precision_study(const Settings& st) {
    const nff::NffScene nffs = load("fig1.nff", st.width, st.height);
    const SceneDesc scene = nffs.desc();
    struct Case {
        const char* method;
        Method m;
        float radius;
        uint32_t n;
    };
    std::vector<Case> cases = {{"RRTA", Method::rrta, 0, 0},
                               {"LMM h=0.15 kI=2", Method::lmm, 0, 0},
                               {"RRTA area light R=0.5 N=16", Method::rrta, 0.5f, 16}};
    std::vector<PathPoint> pts;
    std::vector<std::vector<float>> images(cases.size() * 2);
    std::vector<Config> cfgs;
    pts.resize(cases.size() * 2);
    for (size_t c = 0; c < cases.size(); ++c)
        for (int p = 0; p < 2; ++p) {
            const Path path = p == 0 ? Path::reference : Path::simd;
            host::JobOptions o = job(cases[c].m, path, 1);
            o.light_radius = cases[c].radius, o.light_samples = cases[c].n;
            const size_t i = c * 2 + size_t(p);
            pts[i].method = cases[c].method;
            pts[i].path = p == 0 ? "reference (double)" : "simd (float)";
            std::vector<float>* img = &images[i];
            cfgs.push_back({std::string(cases[c].method) + (p ? " simd" : " ref"),
                            [&scene, o, img]() {
                                host::Prepared prep;
                                host::Frame f;
                                prepare_or_die(scene, o, &prep);
                                render_or_die(scene, prep, o, &f);
                                if (img->empty()) *img = f.rgb;
                                return std::vector<double>{prep.mesh_init_ms + prep.mesh_compute_ms,
                                                           f.render_ms};
                            }});
        }
    const auto med = measure("precision fig1.nff " + size_str(nffs) + ", 1 thread", cfgs, st.reps);
    for (size_t i = 0; i < pts.size(); ++i) {
        pts[i].build_ms = med[i][0], pts[i].render_ms = med[i][1];
        pts[i].err = error_of(images[i], images[i & ~size_t(1)]);
    }
    return pts;
}

// --- Charts ----------------------------------------------------------------------------------

/// Runs tests/bench/plots/<script> with gnuplot, `vars` set by -e; false when it fails.
bool gnuplot(const std::string& script, const std::string& vars) {
    const char* env = std::getenv("LMM_SOURCE_DIR");
    const std::string root = env && *env ? env : ".";
    const std::string cmd =
        "gnuplot -e \"" + vars + "\" '" + root + "/tests/bench/plots/" + script + "'";
    const int rc = std::system(cmd.c_str());
    if (rc != 0) std::fprintf(stderr, "lmm-sweep: gnuplot failed (%d): %s\n", rc, cmd.c_str());
    return rc == 0;
}

bool have_gnuplot() { return std::system("gnuplot --version >/dev/null 2>&1") == 0; }

}  // namespace

int main(int argc, char** argv) {
    set_program_name("lmm-sweep");
    Settings st;
    CommonArgs args;
    if (const int rc = parse_args(argc, argv, usage, &args); rc >= 0) return rc;
    st.quick = args.quick;
    st.dir = args.dir;
    if (args.reps) st.reps = args.reps;
    else if (!st.quick) st.reps = 5;
    if (st.quick) {
        st.width = 320, st.height = 240;
        st.hs = {0.05f, 0.15f, 0.3f};
        st.kis = {1.0f, 2.0f, 3.0f};
        st.radii = {0.5f};
        st.samples = {1, 4, 16, 64};
        st.truth_samples = 256;
    } else {
        st.hs = {0.05f, 0.075f, 0.1f, 0.15f, 0.2f, 0.3f, 0.4f};
        st.kis = {1.0f, 1.5f, 2.0f, 2.5f, 3.0f};
        st.radii = {0.25f, 0.5f, 1.0f};
        st.samples = {1, 4, 16, 64, 256};
    }
    if (!st.dir.empty() && !ensure_dir(st.dir)) return 1;
    print_machine("lmm-sweep: speed against accuracy", st.reps, st.quick);

    // Ground truths first, so that every LMM image of the fig1 sweep is compared with them
    // on its first run and then dropped.
    const nff::NffScene fig1 = load("fig1.nff", st.width, st.height);
    std::vector<std::vector<float>> truths;
    std::vector<SoftStudy> soft(st.radii.size());
    for (size_t r = 0; r < st.radii.size(); ++r) {
        soft[r].radius = st.radii[r];
        truths.push_back(render_truth(st, fig1.desc(), st.radii[r], &soft[r].truth_ms));
    }

    std::vector<SceneSweep> sweeps;
    sweeps.push_back(sweep_scene(st, "fig1.nff", truths));
    sweeps.push_back(sweep_scene(st, "fig5.nff", {}));
    std::vector<Table> tables;
    for (size_t s = 0; s < sweeps.size(); ++s) {
        tables.push_back(sweep_table(st, sweeps[s], int(s + 1)));
        print_markdown(sweep_summary(st, sweeps[s], int(s + 1)));
    }

    // b: best (h, kI) per radius, LMM's curve over h at that kI, area-light sampling.
    const SceneDesc fig1_scene = fig1.desc();
    Table tb;
    tb.id = "soft_shadows";
    tb.title = "3b. Soft shadows: LMM and area-light sampling against the area-light truth, "
               "fig1.nff " + std::to_string(st.width) + "x" + std::to_string(st.height) +
               ", 1 thread";
    tb.header = {"R", "method", "h", "kI", "N", "time ms", "RMSE", "PSNR dB", "bad pixels %",
                 "area time at equal RMSE ms", "area / LMM time"};
    Table tbest;
    tbest.id = "soft_shadows_best";
    tbest.title = "3. Soft shadows: best LMM setting per light radius R, and the time ratio at "
                  "equal error against area-light sampling";
    tbest.header = {"R",       "best h",   "best kI",     "LMM frame ms", "LMM RMSE",
                    "LMM PSNR dB", "area N at equal RMSE", "area ms at equal RMSE",
                    "area / LMM time", "area N=16 RMSE", "area N=16 ms"};
    const std::vector<LmmPoint>& f1 = sweeps[0].points;
    for (size_t r = 0; r < soft.size(); ++r) {
        SoftStudy& s = soft[r];
        for (size_t i = 0; i < f1.size(); ++i)
            if (f1[i].vs_truth[r].rmse < f1[s.best].vs_truth[r].rmse) s.best = i;
        for (size_t i = 0; i < f1.size(); ++i)
            if (f1[i].ki == f1[s.best].ki) s.curve.push_back(i);
        s.area = area_curve(st, fig1_scene, s.radius, truths[r]);
        for (size_t i : s.curve) {
            const LmmPoint& p = f1[i];
            int bound = 0;
            const double at = area_time_at_error(s.area, p.vs_truth[r].rmse, &bound);
            tb.rows.push_back({fmt("%.2f", s.radius), "LMM", fmt("%.3g", p.h), fmt("%.3g", p.ki),
                               "", fmt("%.2f", p.frame_ms), fmt("%.6f", p.vs_truth[r].rmse),
                               psnr_str(p.vs_truth[r].psnr_db),
                               fmt("%.3f", 100 * p.vs_truth[r].bad_pixel_share),
                               fmt("%.2f", at), ratio_str(at, p.frame_ms, bound)});
        }
        for (const AreaPoint& a : s.area)
            tb.rows.push_back({fmt("%.2f", s.radius), "area", "", "", std::to_string(a.n),
                               fmt("%.2f", a.render_ms), fmt("%.6f", a.err.rmse),
                               psnr_str(a.err.psnr_db), fmt("%.3f", 100 * a.err.bad_pixel_share),
                               "", ""});
        const LmmPoint& b = f1[s.best];
        int bound = 0;
        const double at = area_time_at_error(s.area, b.vs_truth[r].rmse, &bound);
        std::string n_eq = "interpolated";
        if (bound == 0) {
            // N at equal error, on the same log-log interpolation.
            for (size_t i = 0; i + 1 < s.area.size(); ++i) {
                const double e0 = s.area[i].err.rmse, e1 = s.area[i + 1].err.rmse,
                             e = b.vs_truth[r].rmse;
                if (e <= e0 && e >= e1 && e0 > e1) {
                    const double f = (std::log(e) - std::log(e0)) / (std::log(e1) - std::log(e0));
                    n_eq = fmt("%.1f", std::exp(std::log(double(s.area[i].n)) +
                                                f * std::log(double(s.area[i + 1].n) /
                                                             double(s.area[i].n))));
                    break;
                }
            }
        } else {
            n_eq = bound < 0 ? "< 1 (N = 1 is closer)" : "> " + std::to_string(s.area.back().n);
        }
        const AreaPoint* a16 = nullptr;
        for (const AreaPoint& a : s.area)
            if (a.n == 16) a16 = &a;
        tbest.rows.push_back(
            {fmt("%.2f", s.radius), fmt("%.3g", b.h), fmt("%.3g", b.ki), fmt("%.1f", b.frame_ms),
             fmt("%.5f", b.vs_truth[r].rmse), psnr_str(b.vs_truth[r].psnr_db), n_eq,
             fmt("%.1f", at), ratio_str(at, b.frame_ms, bound),
             a16 ? fmt("%.5f", a16->err.rmse) : "", a16 ? fmt("%.1f", a16->render_ms) : ""});
    }
    tbest.notes = {
        "Ground truth: RRTA with each light a sphere of radius R sampled by " +
            std::to_string(st.truth_samples) +
            " shadow rays per point (RenderParams::light_radius / light_samples; only V "
            "changes, Omega stays the point light's). Best setting: the swept (h, kI) whose "
            "LMM image has the lowest RMSE against the truth. LMM time = light-mesh build + "
            "render; area time = render (N shadow rays per light per point); both 1 thread, "
            "grid excluded. Equal error: the area-light time at LMM's RMSE, interpolated "
            "log-log between the neighbouring N (the truth's own sampling error is part of "
            "every area error; it bounds how close N = 256 can get). A ratio > 1 means LMM is "
            "faster at its error."};
    print_markdown(tbest);
    print_markdown(tb);

    const std::vector<PathPoint> prec = precision_study(st);
    Table tc;
    tc.id = "precision";
    tc.title = "4. Precision: each path against the reference path, fig1.nff " +
               std::to_string(st.width) + "x" + std::to_string(st.height) + ", 1 thread";
    tc.header = {"method", "path", "build ms", "render ms", "frame ms", "frame / reference",
                 "RMSE vs reference", "PSNR dB", "max abs", "bad pixels %"};
    for (size_t i = 0; i < prec.size(); ++i) {
        const PathPoint& p = prec[i];
        const PathPoint& ref = prec[i & ~size_t(1)];
        tc.rows.push_back({p.method, p.path, fmt("%.1f", p.build_ms), fmt("%.1f", p.render_ms),
                           fmt("%.1f", p.build_ms + p.render_ms),
                           fmt("%.3f", (p.build_ms + p.render_ms) /
                                           (ref.build_ms + ref.render_ms)),
                           fmt("%.3g", p.err.rmse), psnr_str(p.err.psnr_db),
                           fmt("%.3g", p.err.max_abs), fmt("%.4f", 100 * p.err.bad_pixel_share)});
    }
    tc.notes = {"Each path's image against the reference (double) path's image of the same "
                "method and settings. Build = light-mesh build (LMM only). A fixed-point path "
                "becomes another row per method."};
    print_markdown(tc);

    if (st.dir.empty()) return 0;
    bool ok = true;
    tables.push_back(tb);
    tables.push_back(tbest);
    tables.push_back(tc);
    for (const Table& t : tables) ok = write_csv(st.dir, t) && ok;
    // Small data files for the charts.
    {
        Table rr;
        rr.id = "rrta_ms";
        rr.header = {"scene", "rrta_ms"};
        for (const SceneSweep& s : sweeps) rr.rows.push_back({s.scene, fmt("%.3f", s.rrta_ms)});
        ok = write_csv(st.dir, rr) && ok;
    }
    if (!have_gnuplot()) {
        std::fprintf(stderr, "lmm-sweep: gnuplot not found; CSV only (install gnuplot-nox)\n");
        return ok ? 0 : 1;
    }
    const std::string d = st.dir;
    std::string kis, radii;
    for (float k : st.kis) kis += (kis.empty() ? "" : " ") + fmt("%g", double(k));
    for (float r : st.radii) radii += (radii.empty() ? "" : " ") + fmt("%g", double(r));
    std::string bestki, besterr;
    for (size_t r = 0; r < soft.size(); ++r) {
        const LmmPoint& b = sweeps[0].points[soft[r].best];
        bestki += (r ? " " : "") + fmt("%g", double(b.ki));
        besterr += (r ? " " : "") + fmt("%.6g", b.vs_truth[r].rmse);
    }
    for (const SceneSweep& s : sweeps) {
        const std::string stem = s.scene.substr(0, s.scene.find('.'));
        ok = gnuplot("sweep_error_time.gp",
                     "data='" + d + "/lmm_sweep_" + stem + ".csv'; out='" + d +
                         "/error_vs_time_" + stem + ".png'; scene='" + s.scene + " " +
                         std::to_string(st.width) + "x" + std::to_string(st.height) +
                         "'; rrta_ms=" + fmt("%.3f", s.rrta_ms) + "; kis='" + kis + "'") &&
             ok;
    }
    ok = gnuplot("sweep_soft_shadows.gp", "data='" + d + "/soft_shadows.csv'; out='" + d +
                                              "/soft_shadows.png'; radii='" + radii + "'; bestki='" + bestki +
                                              "'; besterr='" + besterr + "'") &&
         ok;
    ok = gnuplot("sweep_precision.gp",
                 "data='" + d + "/precision.csv'; out='" + d + "/precision.png'") &&
         ok;
    std::fprintf(stderr, "lmm-sweep: CSV and charts in %s\n", d.c_str());
    return ok ? 0 : 1;
}
