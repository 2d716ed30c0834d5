// lmm-bench: benchmark of the library's render paths and of the light meshes method.
// Prints Markdown tables on stdout (progress on stderr); every number is the median over
// --reps repetitions after one warm-up run, and the configurations compared in one table
// are run alternately within each repetition (A B A B ...) so that machine noise hits them
// alike. This is a benchmark, not a test: it never fails on a missed target, it reports it.
//
//   lmm-bench [--reps N] [--quick] [--csv DIR]
//
// Scenes are read from $LMM_SOURCE_DIR/demo/scenes/ (LMM_SOURCE_DIR defaults to ".").
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <sys/stat.h>

#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/quaternion.hpp>

#include "glm_convert.h"
#include "nff_reader.h"
#include "render_job.h"

namespace lmm::detail {
const char* simd_arch_name();
int simd_lanes();
}  // namespace lmm::detail

namespace {

using namespace lmm;

const char* usage =
    "usage: lmm-bench [--reps N] [--quick] [--csv DIR]\n"
    "  --reps N   repetitions per configuration, median reported (default 5)\n"
    "  --quick    3 repetitions and fewer scenes, for a fast check\n"
    "  --csv DIR  also write every table as DIR/<table>.csv\n"
    "Scenes come from $LMM_SOURCE_DIR/demo/scenes/ (default: ./demo/scenes/).\n";

// ---------------------------------------------------------------------------------------------
// Output: Markdown tables on stdout, optionally CSV files.

struct Table {
    std::string id;     // CSV file name without extension
    std::string title;  // Markdown heading
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> notes;  // printed under the table
};

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string fmt_u(unsigned long long v) { return std::to_string(v); }

void print_markdown(const Table& t) {
    std::printf("## %s\n\n", t.title.c_str());
    auto line = [](const std::vector<std::string>& cells) {
        std::printf("|");
        for (const std::string& c : cells) std::printf(" %s |", c.c_str());
        std::printf("\n");
    };
    line(t.header);
    std::printf("|");
    for (size_t i = 0; i < t.header.size(); ++i) std::printf(i == 0 ? " --- |" : " ---: |");
    std::printf("\n");
    for (const auto& r : t.rows) line(r);
    if (!t.notes.empty()) std::printf("\n");
    for (const std::string& n : t.notes) std::printf("%s\n", n.c_str());
    std::printf("\n");
    std::fflush(stdout);
}

std::string csv_cell(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

bool write_csv(const std::string& dir, const Table& t) {
    const std::string path = dir + "/" + t.id + ".csv";
    FILE* f = std::fopen(path.c_str(), "w");
    if (!f) {
        std::fprintf(stderr, "lmm-bench: cannot write %s: %s\n", path.c_str(),
                     std::strerror(errno));
        return false;
    }
    auto line = [f](const std::vector<std::string>& cells) {
        for (size_t i = 0; i < cells.size(); ++i)
            std::fprintf(f, "%s%s", i ? "," : "", csv_cell(cells[i]).c_str());
        std::fprintf(f, "\n");
    };
    line(t.header);
    for (const auto& r : t.rows) line(r);
    const bool ok = std::fclose(f) == 0;
    if (!ok) std::fprintf(stderr, "lmm-bench: error writing %s\n", path.c_str());
    return ok;
}

// ---------------------------------------------------------------------------------------------
// Measurement.

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// One measured configuration: run() performs it once and returns its metrics (milliseconds
/// or any other per-run number); the median of every metric is taken over the repetitions.
struct Config {
    std::string label;  // for progress
    std::function<std::vector<double>()> run;
};

/// Runs every configuration once to warm up, then `reps` rounds of all of them in turn
/// (A B C A B C ...). Returns medians[config][metric].
std::vector<std::vector<double>> measure(const std::string& what, const std::vector<Config>& cfgs,
                                         int reps) {
    std::fprintf(stderr, "%s: warm-up", what.c_str());
    std::fflush(stderr);
    for (const Config& c : cfgs) c.run();
    std::vector<std::vector<std::vector<double>>> samples(cfgs.size());  // [cfg][metric][rep]
    for (int r = 0; r < reps; ++r) {
        std::fprintf(stderr, ", rep %d/%d", r + 1, reps);
        std::fflush(stderr);
        for (size_t i = 0; i < cfgs.size(); ++i) {
            const std::vector<double> m = cfgs[i].run();
            if (samples[i].size() < m.size()) samples[i].resize(m.size());
            for (size_t k = 0; k < m.size(); ++k) samples[i][k].push_back(m[k]);
        }
    }
    std::vector<std::vector<double>> med(cfgs.size());
    for (size_t i = 0; i < cfgs.size(); ++i)
        for (const auto& s : samples[i]) med[i].push_back(median(s));
    std::fprintf(stderr, "\n");
    for (size_t i = 0; i < cfgs.size(); ++i) {
        std::fprintf(stderr, "  %-28s", cfgs[i].label.c_str());
        for (double v : med[i]) std::fprintf(stderr, " %10.3f", v);
        std::fprintf(stderr, "\n");
    }
    return med;
}

[[noreturn]] void die(const std::string& msg) {
    std::fprintf(stderr, "lmm-bench: %s\n", msg.c_str());
    std::exit(1);
}

// ---------------------------------------------------------------------------------------------
// Scenes and jobs.

std::string scene_dir() {
    const char* env = std::getenv("LMM_SOURCE_DIR");
    const std::string root = env && *env ? env : ".";
    return root + "/demo/scenes/";
}

nff::NffScene load(const std::string& name, uint32_t width, uint32_t height) {
    nff::NffScene s;
    nff::NffError err;
    if (!nff::read_nff_file(scene_dir() + name, &s, &err))
        die(err.what() + " (set LMM_SOURCE_DIR to the source tree)");
    if (width) s.camera.width = width;
    if (height) s.camera.height = height;
    return s;
}

host::JobOptions job(Method method, Path path, int threads) {
    host::JobOptions o;
    o.method = method;
    o.path = path;
    o.threads = threads;
    o.progress = false;
    return o;
}

void prepare_or_die(const SceneDesc& scene, const host::JobOptions& o, host::Prepared* p) {
    std::string error;
    if (!host::prepare(scene, o, p, &error)) die("prepare: " + error);
}

void render_or_die(const SceneDesc& scene, const host::Prepared& p, const host::JobOptions& o,
                   host::Frame* f) {
    std::string error;
    if (!host::render(scene, p, o, f, &error)) die("render: " + error);
}

uint64_t total_rays(const RayStats& s) {
    return s.eye_rays + s.reflect_rays + s.refract_rays + s.shadow_rays;
}

std::string size_str(const nff::NffScene& s) {
    return std::to_string(s.camera.width) + "x" + std::to_string(s.camera.height);
}

std::vector<int> thread_counts() {
    const unsigned hw = std::thread::hardware_concurrency();
    std::vector<int> t{1};
    if (hw > 1) t.push_back(int(hw));
    return t;
}

// ---------------------------------------------------------------------------------------------
// Machine.

std::string cpu_model() {
    FILE* f = std::fopen("/proc/cpuinfo", "r");
    if (!f) return "unknown";
    char line[512];
    std::string model;
    while (std::fgets(line, sizeof line, f)) {
        const char* keys[] = {"model name", "Model", "Hardware", "cpu model", "uarch"};
        for (const char* k : keys) {
            if (std::strncmp(line, k, std::strlen(k)) != 0) continue;
            const char* colon = std::strchr(line, ':');
            if (!colon) continue;
            std::string v = colon + 1;
            while (!v.empty() && (v.back() == '\n' || v.back() == ' ')) v.pop_back();
            while (!v.empty() && v.front() == ' ') v.erase(v.begin());
            if (!v.empty() && model.empty()) model = v;
        }
        if (!model.empty()) break;
    }
    std::fclose(f);
    return model.empty() ? "unknown" : model;
}

void print_machine(int reps, bool quick) {
    const unsigned hw = std::thread::hardware_concurrency();
    std::printf("# lmm-bench\n\n");
    std::printf("| machine | |\n| --- | --- |\n");
    std::printf("| CPU | %s |\n", cpu_model().c_str());
    std::printf("| logical cores (hardware_concurrency) | %u |\n", hw);
    std::printf("| SIMD arch (simd path) | %s |\n", detail::simd_arch_name());
    std::printf("| SIMD lanes (float) | %d |\n", detail::simd_lanes());
    if (FILE* f = std::fopen("/proc/loadavg", "r")) {
        double l1 = 0, l5 = 0, l15 = 0;
        if (std::fscanf(f, "%lf %lf %lf", &l1, &l5, &l15) == 3)
            std::printf("| load average at start (1/5/15 min) | %.2f %.2f %.2f |\n", l1, l5, l15);
        std::fclose(f);
    }
#ifdef __VERSION__
    std::printf("| compiler | %s |\n", __VERSION__);
#endif
    std::printf("| repetitions | %d (median reported, after 1 warm-up run)%s |\n", reps,
                quick ? ", --quick" : "");
    std::printf("\n");
    std::fflush(stdout);
}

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

/// fig1 with its light replaced by four lights of a quarter of its intensity on a ring of
/// radius 3 around it, in the plane through the light perpendicular to the camera's up.
void four_lights(nff::NffScene* s) {
    const PointLight l = s->lights.at(0);
    const glm::dvec3 centre = to_dvec3(l.position);
    const glm::dvec3 up = glm::normalize(to_dvec3(s->camera.up));
    // A unit vector perpendicular to up, turned about up in quarter turns.
    const glm::dvec3 seed = std::fabs(up.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1);
    const glm::dvec3 a = glm::normalize(glm::cross(up, seed));
    const double radius = 3.0;
    s->lights.clear();
    for (int i = 0; i < 4; ++i) {
        const glm::dquat turn = glm::angleAxis(double(i) * glm::half_pi<double>(), up);
        PointLight q;
        q.position = to_float3(centre + radius * (turn * a));
        q.intensity = to_float3(0.25 * to_dvec3(l.intensity));
        s->lights.push_back(q);
    }
}

Table table_frame(int reps) {
    Table t;
    t.id = "rrta_vs_lmm";
    t.title = "2. RRTA vs LMM frame time, fig1.nff 640x480, h = 0.15, kI = 2, simd path";
    t.header = {"lights",         "threads",        "RRTA render ms", "LMM build ms",
                "LMM render ms",  "LMM frame ms",   "LMM frame / RRTA frame", "target"};
    const std::vector<int> threads = thread_counts();
    for (int lights : {1, 4}) {
        nff::NffScene nffs = load("fig1.nff", 640, 480);
        if (lights == 4) four_lights(&nffs);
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
        "lights on. LMM build = light_mesh_init + light_mesh_compute (compute on the row's "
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
        "bytes. init = light_mesh_init (single-threaded), compute = light_mesh_compute over "
        "all bricks on the row's threads. Each run rebuilds into the memory block of the "
        "previous one (kept from the warm-up), so init makes one walk; a host's first build "
        "(no block yet) adds the size walk, about as long again."};
    return t;
}

bool parse_reps(const char* s, int* out) {
    if (!s) return false;
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || v < 1 || v > 1000) return false;
    *out = int(v);
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    int reps = 5;
    bool quick = false, reps_given = false;
    std::string csv_dir;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::fputs(usage, stdout);
            return 0;
        } else if (a == "--quick") {
            quick = true;
        } else if (a == "--reps") {
            if (!parse_reps(i + 1 < argc ? argv[i + 1] : nullptr, &reps)) {
                std::fprintf(stderr, "lmm-bench: --reps needs a whole number in [1, 1000]\n");
                return 2;
            }
            reps_given = true;
            ++i;
        } else if (a == "--csv") {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "lmm-bench: --csv needs a directory\n");
                return 2;
            }
            csv_dir = argv[++i];
        } else {
            std::fprintf(stderr, "lmm-bench: unknown argument '%s'\n%s", a.c_str(), usage);
            return 2;
        }
    }
    if (quick && !reps_given) reps = 3;
    if (!csv_dir.empty() && mkdir(csv_dir.c_str(), 0777) != 0 && errno != EEXIST) {
        std::fprintf(stderr, "lmm-bench: cannot create %s: %s\n", csv_dir.c_str(),
                     std::strerror(errno));
        return 1;
    }

    print_machine(reps, quick);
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
