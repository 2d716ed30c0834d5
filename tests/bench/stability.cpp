// lmm-stability: where the methods fail. Renders every stability case (the scenes of
// tests/unit/stability_scenes.h) with RRTA and LMM, holds them to the per-pixel oracle of SPEC
// sections 2-3, and measures leaks and false darkening, the m = 0 fallback per (h, kI), scale
// and off-centre behaviour, degenerate input and frame-to-frame flicker. Writes PNG figures
// (RRTA | LMM | difference), CSV tables and gnuplot charts into OUT, Markdown on stdout.
//
//   lmm-stability [--quick] [--out DIR]   (--reps N, for run_bench.sh, is accepted and ignored)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include "../unit/stability_render.h"
#include "../unit/stability_temporal.h"
#include "bench_util.h"
#include "image_io.h"
#include "image_metrics.h"

using namespace lmm;
using namespace lmm::bench;
using namespace lmm::stability;

namespace lmm::detail {
const char* simd_arch_name();
int simd_lanes();
}  // namespace lmm::detail

namespace {

constexpr double ambient = 0.05;
std::string out_dir = "out/bench/lmm-stability";
std::string rerr;  // the last render error

struct Options {
    bool quick = false;
    uint32_t w = 240, h = 180;
};

std::string pct(double share) { return fmt("%.2f", 100.0 * share); }

/// Signed difference LMM - RRTA, 4x: brighter in orange, darker in blue, on black.
std::vector<float> signed_difference(const std::vector<float>& lmm, const std::vector<float>& rrta) {
    std::vector<float> out(lmm.size());
    for (size_t i = 0; i < lmm.size() / 3; ++i) {
        double d = 0;
        for (int k = 0; k < 3; ++k) d += double(lmm[3 * i + k]) - double(rrta[3 * i + k]);
        const float v = float(std::min(1.0, 4.0 * std::fabs(d) / 3.0));
        const float c[3] = {d > 0 ? v : 0.15f * v, d > 0 ? 0.55f * v : 0.45f * v, d > 0 ? 0 : v};
        for (int k = 0; k < 3; ++k) out[3 * i + k] = c[k];
    }
    return out;
}

void strip(const std::string& name, uint32_t w, uint32_t h,
           const std::vector<const std::vector<float>*>& panels) {
    std::vector<img::ImageView> v;
    for (const auto* p : panels) v.push_back({int(w), int(h), p->data()});
    std::string err;
    if (!img::write_side_by_side(out_dir + "/" + name, v, int(panels.size()), 4, {1, 1, 1}, &err))
        die(err);
}

void gnuplot(const std::string& script, const std::string& args) {
    const std::string path = std::string(std::getenv("LMM_SOURCE_DIR") ? std::getenv("LMM_SOURCE_DIR") : ".") +
                             "/tests/bench/plots/" + script;
    const std::string cmd = "gnuplot -e \"" + args + "\" " + path + " 2>&1";
    if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
        std::fprintf(stderr, "lmm-stability: gnuplot not found, chart %s skipped\n", script.c_str());
        return;
    }
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "lmm-stability: %s failed\n", cmd.c_str());
}

// --- 1. Leaks and false darkening against the oracle ------------------------------------------

struct LeakRow {
    std::string id, title;
    double decided = 0;
    size_t off[2] = {0, 0};  // oracle mismatches, reference / simd
    size_t dark = 0, dark_lit = 0, lit = 0, lit_dark = 0;
    double max_leak = 0, max_darkening = 0;  // in shadow-factor units (0..1)
    double fallback_share = 0;
};

void leak_section(const Options& o) {
    Table t;
    t.id = "leaks";
    t.title = "1. Leaks and false darkening: RRTA vs LMM (h = 0.15, kI = 2) against the oracle";
    t.header = {"case", "decided %", "oracle mismatches (ref / simd)", "RRTA-dark px",
                "LMM lights them %", "max leak (s)", "RRTA-lit px", "LMM darkens them %",
                "max darkening (s)", "fallback %"};
    std::vector<Case> cases = oracle_cases(o.w, o.h);
    Case node{"light_on_node", "light on a lattice node (h = 1/8)", sphere_on_floor(o.w, o.h)};
    node.h = 0.125f;
    node.scene.lights.clear();
    node.scene.light({1.75, 0.25, -1.375});  // the node of the unit test, exact in float
    node.scene.light({-4, 6, 2.5}, {0.5, 0.5, 0.5});
    cases.push_back(node);
    for (Case& c : cases) {
        std::fprintf(stderr, "lmm-stability: case %s\n", c.id.c_str());
        LeakRow row;
        row.id = c.id, row.title = c.title;
        const SceneDesc sc = c.scene.desc();
        Rendered keep;
        for (Path path : {Path::reference, Path::simd}) {
            if (o.quick && path == Path::reference) continue;
            Rendered r;
            if (!render_pair(sc, path, c.h, c.ki, &r, &rerr, ambient)) die("render failed: " + c.id + ": " + rerr);
            const OracleCheck k = check_against_oracle(c.scene, r, ambient, oracle_tol(r.lmm_prep.grid));
            row.off[path == Path::simd] = k.lmm_off + k.rrta_off;
            row.decided = double(k.decided) / double(k.pixels);
            if (path == Path::simd) keep = std::move(r);
        }
        // Leak and darkening in shadow-factor units against the oracle's V = 0 / V = 1 values,
        // over pixels whose eye ray meets a diffuse surface some light can reach (n.l > 0).
        const oracle::Lattice L = oracle::lattice_of(keep.lmm_prep.grid, keep.lmm_prep.mesh);
        const auto px = oracle::evaluate(c.scene, L, ambient, oracle_tol(keep.lmm_prep.grid), false);
        for (size_t i = 0; i < px.size(); ++i) {
            const double span = double(px[i].lit[1]) - double(px[i].unlit[1]);
            if (!px[i].hit || span < 0.02) continue;
            const double sr = (double(keep.rrta.rgb[3 * i + 1]) - double(px[i].unlit[1])) / span;
            const double sl = (double(keep.lmm.rgb[3 * i + 1]) - double(px[i].unlit[1])) / span;
            if (sr < 1e-4) {
                ++row.dark;
                if (sl > 0.01) ++row.dark_lit;
                row.max_leak = std::max(row.max_leak, sl - sr);
            } else if (sr > 1 - 1e-4) {
                ++row.lit;
                if (sl < 0.99) ++row.lit_dark;
                row.max_darkening = std::max(row.max_darkening, sr - sl);
            }
        }
        const RayStats& st = keep.lmm.stats;
        row.fallback_share = st.lmm_points ? double(st.lmm_fallbacks) / double(st.lmm_points) : 0;
        const std::vector<float> diff = signed_difference(keep.lmm.rgb, keep.rrta.rgb);
        if (c.id.rfind("room_", 0) == 0) {
            // The closed room is ambient everywhere; the same room without its ceiling (LMM)
            // shows what the test would see if light got in.
            Rendered open;
            if (!render_pair(closed_room(c.wall, false, o.w, o.h).desc(), Path::simd, c.h, c.ki,
                             &open, &rerr, ambient))
                die("open room: " + rerr);
            strip("case_" + c.id + ".png", o.w, o.h,
                  {&keep.rrta.rgb, &keep.lmm.rgb, &diff, &open.lmm.rgb});
        } else {
            strip("case_" + c.id + ".png", o.w, o.h, {&keep.rrta.rgb, &keep.lmm.rgb, &diff});
        }
        t.rows.push_back({c.id, pct(row.decided),
                          (o.quick ? std::string("-") : fmt_u(row.off[0])) + " / " + fmt_u(row.off[1]),
                          fmt_u(row.dark), row.dark ? pct(double(row.dark_lit) / double(row.dark)) : "-",
                          fmt("%.3f", row.max_leak), fmt_u(row.lit),
                          row.lit ? pct(double(row.lit_dark) / double(row.lit)) : "-",
                          fmt("%.3f", row.max_darkening), pct(row.fallback_share)});
    }
    t.notes = {
        "Images " + std::to_string(o.w) + "x" + std::to_string(o.h) +
            ", simd path for the measures; the oracle comparison on both paths (simd only with "
            "--quick). Decided: pixels the oracle is sure of (away from edges, silhouettes and "
            "lattice rounding ties, eye ray on an opaque diffuse surface); oracle mismatches count "
            "decided pixels where RRTA or LMM is off the oracle by more than 1e-5.",
        "s = shadow factor (U - U_unlit) / (U_lit - U_unlit), from the oracle's values with V = 0 "
        "and V = 1. RRTA-dark: s = 0 (every shadow ray blocked); LMM lights them: LMM s > 0.01 "
        "there (soft shadow spilling into the umbra, or a leak); max leak: the largest LMM s - RRTA "
        "s on them. RRTA-lit: s = 1; LMM darkens: LMM s < 0.99; max darkening: largest RRTA s - "
        "LMM s. Figures: case_<id>.png, RRTA | LMM | LMM - RRTA x4 (orange brighter, blue darker); "
        "the room figures add a fourth panel, LMM of the same room without its ceiling (the "
        "control)."};
    print_markdown(t);
    write_csv(out_dir, t);
}

// --- 2. The m = 0 fallback per (h, kI) ---------------------------------------------------------

void fallback_section(const Options& o) {
    Table t;
    t.id = "fallback";
    t.title = "2. The m = 0 fallback: share of shaded points with an empty D(P)";
    t.header = {"scene", "h", "kI", "r", "shaded points", "fallbacks", "fallback %"};
    const std::vector<float> hs = o.quick ? std::vector<float>{0.05f, 0.15f, 0.3f}
                                          : std::vector<float>{0.05f, 0.1f, 0.15f, 0.2f, 0.3f, 0.4f};
    const std::vector<float> kis = o.quick ? std::vector<float>{0.5f, 1, 1.5f, 2, 3}
                                           : std::vector<float>{0.5f, 0.75f, 1, 1.25f, 1.5f, 2, 2.5f, 3};
    const uint32_t w = o.quick ? 80 : 160, hh = o.quick ? 60 : 120;
    nff::NffScene fig1 = load("fig1.nff", w, hh);
    FILE* csv = std::fopen((out_dir + "/fallback_chart.csv").c_str(), "w");
    if (!csv) die("cannot write fallback_chart.csv");
    for (int sidx = 0; sidx < 2; ++sidx) {
        for (float h : hs) {
            for (float ki : kis) {
                Scene s = sphere_on_floor(w, hh, double(h) * double(ki));
                const SceneDesc sc = sidx == 0 ? s.desc() : fig1.desc();
                host::JobOptions jo = job(Method::lmm, Path::simd, 2);
                jo.h = h, jo.ki = ki, jo.ambient = float(ambient);
                host::Prepared p;
                host::Frame f;
                prepare_or_die(sc, jo, &p);
                render_or_die(sc, p, jo, &f);
                const double share = f.stats.lmm_points ? double(f.stats.lmm_fallbacks) /
                                                              double(f.stats.lmm_points)
                                                        : 0;
                const char* name = sidx == 0 ? "sphere_on_floor" : "fig1.nff";
                t.rows.push_back({name, fmt("%.2f", double(h)), fmt("%.2f", double(ki)),
                                  fmt("%.3f", double(h) * double(ki)), fmt_u(f.stats.lmm_points),
                                  fmt_u(f.stats.lmm_fallbacks), fmt("%.3f", 100 * share)});
                std::fprintf(csv, "%d %g %g %.6f\n", sidx, double(h), double(ki), 100 * share);
            }
            std::fprintf(csv, "\n");
        }
        std::fprintf(csv, "\n");
    }
    std::fclose(csv);
    // Where: the oracle's fallback points at (0.15, 1) on the sphere scene, in red over RRTA.
    {
        Scene s = sphere_on_floor(o.w, o.h, 0.15);
        Rendered r;
        if (!render_pair(s.desc(), Path::simd, 0.15f, 1.0f, &r, &rerr, ambient)) die("fallback map");
        const oracle::Lattice L = oracle::lattice_of(r.lmm_prep.grid, r.lmm_prep.mesh);
        const auto px = oracle::evaluate(s, L, ambient, oracle_tol(r.lmm_prep.grid));
        std::vector<float> map = r.rrta.rgb;
        for (size_t i = 0; i < px.size(); ++i) {
            const float g = 0.3f * (map[3 * i] + map[3 * i + 1] + map[3 * i + 2]) / 3;
            const bool fb = px[i].fallback, und = !px[i].decided && px[i].lmm_points;
            map[3 * i] = fb ? 0.9f : (und ? 0.6f : g);
            map[3 * i + 1] = fb ? 0.1f : (und ? 0.6f : g);
            map[3 * i + 2] = fb ? 0.1f : (und ? 0.1f : g);
        }
        strip("fallback_map.png", o.w, o.h, {&r.rrta.rgb, &r.lmm.rgb, &map});
    }
    t.notes = {"Simd path, " + std::to_string(w) + "x" + std::to_string(hh) +
                   " (sphere_on_floor: the test scene; fig1.nff: the paper scene). Shaded points = "
                   "RayStats::lmm_points (eye and secondary hits with some n.l > 0); fallback = "
                   "m = 0, shaded with shadow rays (RRTA's value, checked bit for bit by the tests).",
               "Chart: fallback_chart.png. Map: fallback_map.png, RRTA | LMM | oracle's fallback "
               "points in red (yellow: not decided by the oracle), h = 0.15, kI = 1."};
    print_markdown(t);
    write_csv(out_dir, t);
    gnuplot("stability_fallback.gp", "data='" + out_dir + "/fallback_chart.csv'; out='" + out_dir +
                                         "/fallback_chart.png'");
}

// --- 3. Scale and off-centre -------------------------------------------------------------------

void scale_section(const Options& o) {
    Table t;
    t.id = "scale";
    t.title = "3. Scale and off-centre: the sphere scene scaled or moved, against the unscaled picture";
    t.header = {"placement", "path", "RRTA bad px %", "LMM bad px %", "RRTA px outside 3x3 range",
                "LMM px outside 3x3 range", "spawn offset (scene units / scale)"};
    const struct {
        double s;
        oracle::V3 shift;
        const char* name;
    } pl[] = {{1e-3, {0, 0, 0}, "scale 1e-3"}, {1e-1, {0, 0, 0}, "scale 0.1"}, {10, {0, 0, 0}, "scale 10"},
              {1e4, {0, 0, 0}, "scale 1e4"},   {1, {1e3, 0, 0}, "offset 1e3 (x)"},
              {1, {1e4, 0, 0}, "offset 1e4 (x)"}, {1, {1e4, 1e4, 1e4}, "offset 1e4 (x, y, z)"}};
    const Scene base = sphere_on_floor(o.w, o.h);
    const size_t npx = size_t(o.w) * o.h;
    for (Path path : {Path::reference, Path::simd}) {
        if (o.quick && path == Path::reference) continue;
        Rendered ref;
        if (!render_pair(Scene(base).desc(), path, default_h, default_ki, &ref, &rerr, ambient)) die("scale ref");
        for (const auto& p : pl) {
            Scene s = oracle::transformed(base, p.s, p.shift);
            Rendered r;
            if (!render_pair(s.desc(), path, float(default_h * p.s), default_ki, &r, &rerr, ambient))
                die(std::string("scale ") + p.name);
            const img::ImageError er = img::compare_images(r.rrta.rgb.data(), ref.rrta.rgb.data(), npx);
            const img::ImageError el = img::compare_images(r.lmm.rgb.data(), ref.lmm.rgb.data(), npx);
            auto outside = [&](const std::vector<float>& a, const std::vector<float>& b) {
                return outside_neighbourhood(a, b, int(o.w), int(o.h));
            };
            const Grid& g = r.lmm_prep.grid;
            double mag = 0, diag2 = 0;
            for (int k = 0; k < 3; ++k) {
                const double lo = double((&g.bounds_min.x)[k]), hi = double((&g.bounds_max.x)[k]);
                mag = std::max({mag, std::fabs(lo), std::fabs(hi)});
                diag2 += (hi - lo) * (hi - lo);
            }
            // lib/src/geom/grid_data.h: spawn_offset_for(diagonal, extent).
            const double diag = std::sqrt(diag2), extent = std::max(mag, diag);
            const double offset = std::ldexp(1.0, -23) * std::max(128.0 * diag, 16.0 * extent);
            t.rows.push_back({p.name, path == Path::simd ? "simd" : "reference",
                              pct(er.bad_pixel_share), pct(el.bad_pixel_share),
                              fmt_u(outside(r.rrta.rgb, ref.rrta.rgb)), fmt_u(outside(r.lmm.rgb, ref.lmm.rgb)),
                              fmt("%.2e", offset / p.s)});
            if (path == Path::simd && std::string(p.name) == "offset 1e4 (x)") {
                const std::vector<float> d = signed_difference(r.rrta.rgb, ref.rrta.rgb);
                strip("offcentre_shadow_shift.png", o.w, o.h, {&ref.rrta.rgb, &r.rrta.rgb, &d});
            }
        }
    }
    t.notes = {"Bad px: SPEC section 5 (8-bit sRGB differs by more than 1). Outside 3x3 range: pixels "
               "whose 8-bit value lies outside the unscaled picture's 3x3 neighbourhood range +-1 "
               "(what acne, holes or lost shadows produce; a sub-pixel shift does not). The spawn "
               "offset is max(2^7 float epsilons of the diagonal, 2^4 of the extent = max(diagonal, "
               "largest coordinate)), shown divided by the scale (unscaled scene: 2.6e-4).",
               "Figure offcentre_shadow_shift.png: RRTA at the origin | RRTA 1e4 away along x | "
               "difference x4 (simd; the reference path gives the same picture, as it uses the "
               "same offset)."};
    print_markdown(t);
    write_csv(out_dir, t);
}

// --- 4. Degenerate input -----------------------------------------------------------------------

void degenerate_section() {
    Table t;
    t.id = "degenerate";
    t.title = "4. Degenerate input: the Status and message each gets";
    t.header = {"input", "call", "status", "message"};
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    struct Edit {
        const char* what;
        void (*apply)(Scene&);
    };
    const Edit edits[] = {
        {"sphere radius 0", [](Scene& s) { s.balls[0].r = 0; }},
        {"sphere radius Inf", [](Scene& s) { s.balls[0].r = double(std::numeric_limits<float>::infinity()); }},
        {"box corner NaN", [](Scene& s) { s.blocks[1].hi.z = double(std::numeric_limits<float>::quiet_NaN()); }},
        {"colour NaN", [](Scene& s) { s.mats[1].colour.y = double(std::numeric_limits<float>::quiet_NaN()); }},
        {"T = 1.5", [](Scene& s) { s.mats[1].t = 1.5; }},
        {"light position Inf", [](Scene& s) { s.lights[0].position.x = std::numeric_limits<float>::infinity(); }},
        {"camera angle 180", [](Scene& s) { s.camera.angle_deg = 180; }},
        {"camera up along the view up to float rounding", [](Scene& s) {
             s.camera.up = oracle::f3(oracle::v3(s.camera.at) - oracle::v3(s.camera.from));
         }},
        {"spheres at +-3e38", [](Scene& s) {
             s.ball({3e38, 0, 0}, 1, 0), s.ball({-3e38, 0, 0}, 1, 0);
         }},
    };
    for (const Edit& e : edits) {
        Scene s = sphere_on_floor(32, 24);
        e.apply(s);
        const SceneDesc sc = s.desc();
        Diagnostic d;
        Status st = scene_validate(sc, &d);
        std::string call = "scene_validate";
        if (st == Status::ok) {
            host::JobOptions o = job(Method::lmm, Path::simd, 1);
            host::Prepared p;
            std::string err;
            call = "grid + light mesh (h = 0.15)";
            if (host::prepare(sc, o, &p, &err)) {
                t.rows.push_back({e.what, call, "ok", "(renders)"});
                continue;
            }
            t.rows.push_back({e.what, call, "refused", err});
            continue;
        }
        t.rows.push_back({e.what, call, status_name(st), d.message});
    }
    // Zero-area triangle, a scene changed after the grid build, h and kI, memory.
    {
        Scene s = sphere_on_floor(32, 24);
        SceneDesc sc = s.desc();
        Triangle tri{};
        tri.v[0] = {0, 0, 0}, tri.v[1] = {1, 1, 1}, tri.v[2] = {2, 2, 2};
        sc.triangles = &tri, sc.triangle_count = 1;
        Diagnostic d;
        const Status st = scene_validate(sc, &d);
        t.rows.push_back({"zero-area triangle", "scene_validate", status_name(st), d.message});
    }
    {
        Scene s = sphere_on_floor(32, 24);
        SceneDesc sc = s.desc();
        host::JobOptions o = job(Method::lmm, Path::simd, 1);
        host::Prepared p;
        prepare_or_die(sc, o, &p);
        sc.camera.angle_deg = nan;
        std::vector<float> rgb(32 * 3);
        RenderParams rp;
        Diagnostic d;
        const Status st = render_rows(sc, p.grid, &p.mesh, rp, 0, 1, rgb.data(), nullptr, 0, nullptr, &d);
        t.rows.push_back({"camera angle set to NaN after the build", "render_rows", status_name(st), d.message});
        for (const auto& hk : {std::pair<float, float>{1e-6f, 2}, {nan, 2}, {0.15f, 4.5f}, {0.15f, inf}}) {
            LightMeshParams lp;
            lp.h = hk.first, lp.ki = hk.second;
            size_t n = 0;
            Diagnostic dd;
            const Status s2 = light_mesh_required_bytes(sc, p.grid, lp, &n, &dd);
            t.rows.push_back({"h = " + fmt("%g", double(hk.first)) + ", kI = " + fmt("%g", double(hk.second)),
                              "light_mesh_required_bytes", status_name(s2), dd.message});
        }
        LightMeshParams lp;
        lp.h = 0.02f;
        size_t n = 0;
        if (light_mesh_required_bytes(sc, p.grid, lp, &n, nullptr) != Status::ok) die("size query");
        host::AlignedBuffer small;
        small.resize(1 << 20);
        LightMesh m;
        Diagnostic dd;
        const Status s3 = light_mesh_init(sc, p.grid, lp, small.data(), small.size(), &m, &dd);
        t.rows.push_back({"h = 0.02 in 1 MiB", "light_mesh_init", status_name(s3),
                          std::string(dd.message) + " (bytes_needed = " + fmt_u(dd.bytes_needed) + ")"});
    }
    t.notes = {"Every row is also a unit test (tests/unit/stability_degenerate_test.cpp, with many "
               "more inputs). None crashes; no NaN reaches a pixel."};
    print_markdown(t);
    write_csv(out_dir, t);
}

// --- 5. Temporal stability ---------------------------------------------------------------------

void temporal_section(const Options& o) {
    Table t;
    t.id = "flicker";
    t.title = "5. Temporal stability: frame-to-frame flicker, 60 steps";
    t.header = {"motion", "step", "mean RRTA", "mean LMM", "LMM / RRTA", "max RRTA", "max LMM",
                "worst LMM pair", "mask px (first pair)"};
    const int frames = o.quick ? 31 : 61;
    FILE* csv = std::fopen((out_dir + "/flicker_chart.csv").c_str(), "w");
    if (!csv) die("cannot write flicker_chart.csv");
    for (int cam = 1; cam >= 0; --cam) {
        const double step = cam ? 0.25 : 0.02;
        std::fprintf(stderr, "lmm-stability: flicker, %s moves\n", cam ? "camera" : "light");
        const FlickerSeries f = flicker(sphere_on_floor(o.w, o.h), cam, frames, step, Path::simd, true);
        if (!f.error.empty()) die(f.error);
        double sr = 0, sl = 0, mr = 0, ml = 0;
        size_t worst = 0;
        for (size_t k = 0; k < f.rrta.size(); ++k) {
            sr += f.rrta[k], sl += f.lmm[k];
            mr = std::max(mr, f.rrta[k]);
            if (f.lmm[k] > ml) ml = f.lmm[k], worst = k;
            std::fprintf(csv, "%d %zu %.6f %.6f\n", cam, k + 1, f.rrta[k], f.lmm[k]);
        }
        std::fprintf(csv, "\n\n");
        const double n = double(f.rrta.size());
        t.rows.push_back({cam ? "camera orbit" : "light along x", cam ? "0.25 deg" : "0.02 units",
                          fmt("%.5f", sr / n), fmt("%.5f", sl / n), fmt("%.3f", sl / sr),
                          fmt("%.5f", mr), fmt("%.5f", ml),
                          std::to_string(worst) + " -> " + std::to_string(worst + 1), fmt_u(f.mask[0])});
        // The worst LMM pair: both frames and their difference, LMM above RRTA.
        std::vector<float> dl(f.lmm_frames[worst].size()), dr(dl.size());
        for (size_t i = 0; i < dl.size(); ++i) {
            dl[i] = 8.0f * std::fabs(f.lmm_frames[worst + 1][i] - f.lmm_frames[worst][i]);
            dr[i] = 8.0f * std::fabs(f.rrta_frames[worst + 1][i] - f.rrta_frames[worst][i]);
        }
        const std::string name = cam ? "flicker_worst_camera.png" : "flicker_worst_light.png";
        std::vector<img::ImageView> v = {
            {int(o.w), int(o.h), f.lmm_frames[worst].data()}, {int(o.w), int(o.h), f.lmm_frames[worst + 1].data()},
            {int(o.w), int(o.h), dl.data()}, {int(o.w), int(o.h), f.rrta_frames[worst].data()},
            {int(o.w), int(o.h), f.rrta_frames[worst + 1].data()}, {int(o.w), int(o.h), dr.data()}};
        std::string err;
        if (!img::write_side_by_side(out_dir + "/" + name, v, 3, 4, {1, 1, 1}, &err)) die(err);
    }
    std::fclose(csv);
    t.notes = {"Sphere scene, " + std::to_string(o.w) + "x" + std::to_string(o.h) + ", simd path, " +
                   std::to_string(frames - 1) + " frame pairs. Flicker of a pair = mean |s(k+1) - s(k)| of the "
                   "shadow factor over the pixels in shadow or penumbra in either frame by either "
                   "method (one mask for both). The light mesh is rebuilt for every light position "
                   "and kept for the camera orbit.",
               "Chart flicker_chart.png; worst LMM pair: flicker_worst_light.png and "
               "flicker_worst_camera.png (top: LMM frame k | k + 1 | difference x8; bottom: RRTA)."};
    print_markdown(t);
    write_csv(out_dir, t);
    gnuplot("stability_flicker.gp",
            "data='" + out_dir + "/flicker_chart.csv'; out='" + out_dir + "/flicker_chart.png'");
}

}  // namespace

int main(int argc, char** argv) {
    set_program_name("lmm-stability");
    Options o;
    // --reps is accepted like every benchmark's, but nothing here is timed or repeated.
    const char* usage =
        "usage: lmm-stability [--quick] [--out DIR]\n"
        "  --quick    120x90 images, simd path only\n"
        "  --out DIR  figures and CSV files (default out/bench/lmm-stability; --csv too)\n";
    CommonArgs args;
    if (const int rc = parse_args(argc, argv, usage, &args); rc >= 0) return rc;
    o.quick = args.quick;
    if (!args.dir.empty()) out_dir = args.dir;
    if (o.quick) o.w = 120, o.h = 90;
    if (!ensure_dir(out_dir)) return 1;
    // Not bench::print_machine: nothing here is timed or repeated; the measures are exact
    // functions of the scenes.
    std::printf("# lmm-stability: where the methods fail\n\n%s, %u logical cores, simd path %s "
                "(%d float lanes), compiler %s%s. Every number below is deterministic (no timing).\n\n",
                cpu_model().c_str(), std::thread::hardware_concurrency(), detail::simd_arch_name(),
                detail::simd_lanes(), __VERSION__, o.quick ? ", --quick" : "");
    leak_section(o);
    fallback_section(o);
    scale_section(o);
    degenerate_section();
    temporal_section(o);
    std::printf("Figures and CSV files: %s/\n", out_dir.c_str());
    return 0;
}
