#include "bench_util.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <sys/stat.h>

#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/quaternion.hpp>

#include "glm_convert.h"

namespace lmm::detail {
const char* simd_arch_name();
int simd_lanes();
}  // namespace lmm::detail

namespace lmm::bench {
namespace {
std::string program = "lmm-bench";

std::string csv_cell(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}
}  // namespace

void set_program_name(const char* name) { program = name; }

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string fmt_u(unsigned long long v) { return std::to_string(v); }

void print_markdown(const Table& t, FILE* md) {
    for (FILE* out : {stdout, md}) {
        if (!out) continue;
        std::fprintf(out, "## %s\n\n", t.title.c_str());
        auto line = [out](const std::vector<std::string>& cells) {
            std::fprintf(out, "|");
            for (const std::string& c : cells) std::fprintf(out, " %s |", c.c_str());
            std::fprintf(out, "\n");
        };
        line(t.header);
        std::fprintf(out, "|");
        for (size_t i = 0; i < t.header.size(); ++i)
            std::fprintf(out, i == 0 ? " --- |" : " ---: |");
        std::fprintf(out, "\n");
        for (const auto& r : t.rows) line(r);
        if (!t.notes.empty()) std::fprintf(out, "\n");
        for (const std::string& n : t.notes) std::fprintf(out, "%s\n", n.c_str());
        std::fprintf(out, "\n");
        std::fflush(out);
    }
}

bool write_csv(const std::string& dir, const Table& t) {
    const std::string path = dir + "/" + t.id + ".csv";
    FILE* f = std::fopen(path.c_str(), "w");
    if (!f) {
        std::fprintf(stderr, "%s: cannot write %s: %s\n", program.c_str(), path.c_str(),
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
    if (!ok) std::fprintf(stderr, "%s: error writing %s\n", program.c_str(), path.c_str());
    return ok;
}

bool ensure_dir(const std::string& dir) {
    for (size_t pos = 1; pos <= dir.size(); ++pos) {
        if (pos < dir.size() && dir[pos] != '/') continue;
        const std::string part = dir.substr(0, pos);
        if (mkdir(part.c_str(), 0777) != 0 && errno != EEXIST) {
            std::fprintf(stderr, "%s: cannot create %s: %s\n", program.c_str(), part.c_str(),
                         std::strerror(errno));
            return false;
        }
    }
    return true;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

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

void die(const std::string& msg) {
    std::fprintf(stderr, "%s: %s\n", program.c_str(), msg.c_str());
    std::exit(1);
}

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

void ring_lights(nff::NffScene* s, int n, double radius) {
    const PointLight l = s->lights.at(0);
    const glm::dvec3 centre = to_dvec3(l.position);
    const glm::dvec3 up = glm::normalize(to_dvec3(s->camera.up));
    // A unit vector perpendicular to up, turned about up in steps of a full turn / n.
    const glm::dvec3 seed = std::fabs(up.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 0, 1);
    const glm::dvec3 a = glm::normalize(glm::cross(up, seed));
    s->lights.clear();
    for (int i = 0; i < n; ++i) {
        const glm::dquat turn = glm::angleAxis(double(i) * glm::two_pi<double>() / n, up);
        PointLight q;
        q.position = to_float3(centre + radius * (turn * a));
        q.intensity = to_float3(to_dvec3(l.intensity) / double(n));
        s->lights.push_back(q);
    }
}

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

void print_machine(const char* program_title, int reps, bool quick, FILE* md) {
    const unsigned hw = std::thread::hardware_concurrency();
    double l1 = 0, l5 = 0, l15 = 0;
    bool load_ok = false;
    if (FILE* f = std::fopen("/proc/loadavg", "r")) {
        load_ok = std::fscanf(f, "%lf %lf %lf", &l1, &l5, &l15) == 3;
        std::fclose(f);
    }
    for (FILE* out : {stdout, md}) {
        if (!out) continue;
        std::fprintf(out, "# %s\n\n", program_title);
        std::fprintf(out, "| machine | |\n| --- | --- |\n");
        std::fprintf(out, "| CPU | %s |\n", cpu_model().c_str());
        std::fprintf(out, "| logical cores (hardware_concurrency) | %u |\n", hw);
        std::fprintf(out, "| SIMD arch (simd path) | %s |\n", detail::simd_arch_name());
        std::fprintf(out, "| SIMD lanes (float) | %d |\n", detail::simd_lanes());
        if (load_ok)
            std::fprintf(out, "| load average at start (1/5/15 min) | %.2f %.2f %.2f |\n", l1,
                         l5, l15);
#ifdef __VERSION__
        std::fprintf(out, "| compiler | %s |\n", __VERSION__);
#endif
        std::fprintf(out, "| repetitions | %d (median reported, after 1 warm-up run)%s |\n",
                     reps, quick ? ", --quick" : "");
        std::fprintf(out, "\n");
        std::fflush(out);
    }
}

bool parse_int(const char* s, int lo, int hi, int* out) {
    if (!s) return false;
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || v < lo || v > hi) return false;
    *out = int(v);
    return true;
}

int parse_args(int argc, char** argv, const char* usage, CommonArgs* args,
               const OwnOptions& own) {
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--help" || arg == "-h") {
            std::fputs(usage, stdout);
            return 0;
        } else if (arg == "--quick") {
            args->quick = true;
        } else if (arg == "--reps") {
            if (!parse_int(i + 1 < argc ? argv[i + 1] : nullptr, 1, 1000, &args->reps)) {
                std::fprintf(stderr, "%s: --reps needs a whole number in [1, 1000]\n",
                             program.c_str());
                return 2;
            }
            ++i;
        } else if (arg == "--out" || arg == "--csv") {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s: %s needs a directory\n", program.c_str(),
                             arg.c_str());
                return 2;
            }
            args->dir = argv[++i];
        } else {
            const ArgStatus st = own ? own(argc, argv, &i) : ArgStatus::unknown;
            if (st == ArgStatus::bad) return 2;
            if (st == ArgStatus::unknown) {
                std::fprintf(stderr, "%s: unknown argument '%s'\n%s", program.c_str(),
                             arg.c_str(), usage);
                return 2;
            }
        }
    }
    return -1;
}

}  // namespace lmm::bench
