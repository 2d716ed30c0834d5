// lmm-demo: renders an NFF scene with RRTA or LMM and writes PREFIX.png and PREFIX.pfm.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>

#include "image_io.h"
#include "nff_reader.h"
#include "render_job.h"

namespace lmm::detail {
const char* simd_arch_name();
int simd_lanes();
}  // namespace lmm::detail

namespace {

const char* usage =
    "usage: lmm-demo SCENE.nff [--method rrta|lmm] [--h H] [--ki K] [--width W --height H]\n"
    "                [--spd] [--ambient A] [--path reference|simd] [--threads N]\n"
    "                [--out PREFIX] [--stats] [--literal] [--no-seal] [--cull-unseen]\n"
    "                [--quiet] [--light-radius R [--light-samples N]]\n"
    "  --method   rrta: Whitted ray tracing with shadow rays; lmm: light meshes (default)\n"
    "  --h        light mesh step in scene units (default 0.15)\n"
    "  --ki       interpolation factor, radius r = ki * h, in (0, 4] (default 2)\n"
    "  --width/--height  image size (default: the NFF resolution)\n"
    "  --spd      SPD mode: rays through pixel corners, every ray of the SPD rules traced\n"
    "  --ambient  ambient intensity A (default 0.05)\n"
    "  --path     reference (double, scalar) or simd (float, widest xsimd arch; default)\n"
    "  --threads  worker threads (default: all cores)\n"
    "  --out      output prefix (default: the scene name); writes PREFIX.png and PREFIX.pfm\n"
    "  --stats    print one JSON line of ray statistics and timings\n"
    "  --literal  LMM without its exact shortcuts (same picture, slower)\n"
    "  --no-seal  store the light-mesh nodes inside opaque closed solids too (same picture)\n"
    "  --cull-unseen  leave out the nodes near only sides no ray reaches (same picture)\n"
    "  --light-radius  RRTA with spherical area lights of radius R (scene units) instead of\n"
    "             point lights: soft shadows by N shadow rays per light per point\n"
    "  --light-samples N  shadow rays per light per point, 1..65536 (default 64)\n";

bool parse_float(const char* name, const char* s, float lo, float hi, bool lo_open, float* out) {
    if (!s) {
        std::fprintf(stderr, "lmm-demo: %s needs a value\n", name);
        return false;
    }
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    if (end == s || *end != '\0' || errno == ERANGE || !std::isfinite(v) ||
        (lo_open ? !(v > lo) : !(v >= lo)) || !(v <= hi)) {
        std::fprintf(stderr, "lmm-demo: %s '%s' is not a number in %c%g, %g]\n", name, s,
                     lo_open ? '(' : '[', double(lo), double(hi));
        return false;
    }
    *out = float(v);
    return true;
}

bool parse_uint(const char* name, const char* s, unsigned long lo, unsigned long hi,
                uint32_t* out) {
    if (!s) {
        std::fprintf(stderr, "lmm-demo: %s needs a value\n", name);
        return false;
    }
    errno = 0;
    char* end = nullptr;
    const unsigned long v = std::strtoul(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || s[0] == '-' || v < lo || v > hi) {
        std::fprintf(stderr, "lmm-demo: %s '%s' is not a whole number in [%lu, %lu]\n", name, s,
                     lo, hi);
        return false;
    }
    *out = uint32_t(v);
    return true;
}

std::string stem(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    const size_t dot = name.rfind('.');
    return dot == std::string::npos ? name : name.substr(0, dot);
}

}  // namespace

int main(int argc, char** argv) {
    using namespace lmm;
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::fputs(usage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    host::JobOptions opt;
    const unsigned hw = std::thread::hardware_concurrency();
    opt.threads = hw ? int(hw) : 1;
    std::string scene_path, prefix;
    uint32_t width = 0, height = 0, threads = uint32_t(opt.threads);
    bool stats = false, quiet = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
        bool ok = true, takes = true;
        if (a == "--method") {
            if (v && !std::strcmp(v, "rrta")) opt.method = Method::rrta;
            else if (v && !std::strcmp(v, "lmm")) opt.method = Method::lmm;
            else ok = false, std::fprintf(stderr, "lmm-demo: --method is rrta or lmm\n");
        } else if (a == "--path") {
            if (v && !std::strcmp(v, "reference")) opt.path = Path::reference;
            else if (v && !std::strcmp(v, "simd")) opt.path = Path::simd;
            else ok = false, std::fprintf(stderr, "lmm-demo: --path is reference or simd\n");
        } else if (a == "--h") ok = parse_float("--h", v, 0, 1e30f, true, &opt.h);
        else if (a == "--ki") ok = parse_float("--ki", v, 0, lmm::max_ki, true, &opt.ki);
        else if (a == "--ambient") ok = parse_float("--ambient", v, 0, 1e30f, false, &opt.ambient);
        else if (a == "--width") ok = parse_uint("--width", v, 1, 65536, &width);
        else if (a == "--height") ok = parse_uint("--height", v, 2, 65536, &height);
        else if (a == "--threads") ok = parse_uint("--threads", v, 1, 1024, &threads);
        else if (a == "--out") ok = v != nullptr, prefix = v ? v : "";
        else if (a == "--light-radius")
            ok = parse_float("--light-radius", v, 0, 1e30f, true, &opt.light_radius);
        else if (a == "--light-samples")
            ok = parse_uint("--light-samples", v, 1, lmm::max_light_samples, &opt.light_samples);
        else {
            takes = false;
            if (a == "--spd") opt.spd = true;
            else if (a == "--stats") stats = true;
            else if (a == "--literal") opt.lmm_shortcuts = false;
            else if (a == "--no-seal") opt.seal_solids = false;
            else if (a == "--cull-unseen") opt.cull_unseen_sides = true;
            else if (a == "--quiet") quiet = true;
            else if (!a.empty() && a[0] == '-') {
                std::fprintf(stderr, "lmm-demo: unknown option '%s'\n%s", a.c_str(), usage);
                return 2;
            } else if (scene_path.empty()) scene_path = a;
            else {
                std::fprintf(stderr, "lmm-demo: more than one scene ('%s')\n", a.c_str());
                return 2;
            }
        }
        if (!ok) return 2;
        if (takes) ++i;
    }
    if (scene_path.empty()) {
        std::fprintf(stderr, "lmm-demo: no scene given\n%s", usage);
        return 2;
    }
    opt.threads = int(threads);
    opt.progress = !quiet;
    if (opt.light_samples && opt.light_radius == 0) {
        std::fprintf(stderr, "lmm-demo: --light-samples needs --light-radius\n");
        return 2;
    }
    if (opt.light_radius > 0) {
        if (opt.method != Method::rrta) {
            std::fprintf(stderr, "lmm-demo: --light-radius needs --method rrta (area-light "
                                 "sampling is the ray-traced ground truth of soft shadows)\n");
            return 2;
        }
        if (!opt.light_samples) opt.light_samples = 64;
    }
    nff::NffScene nffs;
    nff::NffError err;
    if (!nff::read_nff_file(scene_path, &nffs, &err)) {
        std::fprintf(stderr, "lmm-demo: %s\n", err.what().c_str());
        return 1;
    }
    if (width) nffs.camera.width = width;
    if (height) nffs.camera.height = height;
    const SceneDesc scene = nffs.desc();
    if (prefix.empty()) prefix = stem(scene_path);

    host::Prepared prep;
    host::Frame frame;
    std::string error;
    if (!host::run(scene, opt, &prep, &frame, &error)) {
        std::fprintf(stderr, "lmm-demo: %s: %s\n", scene_path.c_str(), error.c_str());
        return 1;
    }
    std::string ioerr;
    const int W = int(frame.width), H = int(frame.height);
    if (!img::write_png(prefix + ".png", W, H, frame.rgb.data(), &ioerr) ||
        !img::write_pfm(prefix + ".pfm", W, H, frame.rgb.data(), &ioerr)) {
        std::fprintf(stderr, "lmm-demo: %s\n", ioerr.c_str());
        return 1;
    }
    if (stats) {
        const RayStats& s = frame.stats;
        const double mean_m = s.lmm_full_points ? double(s.lmm_nodes) / double(s.lmm_full_points) : 0;
        const double fallback = s.lmm_points ? double(s.lmm_fallbacks) / double(s.lmm_points) : 0;
        std::printf(
            "{\"scene\":\"%s\",\"method\":\"%s\",\"path\":\"%s\",\"arch\":\"%s\",\"lanes\":%d,"
            "\"width\":%d,\"height\":%d,\"threads\":%d,\"eye_rays\":%llu,\"eye_hit_rays\":%llu,"
            "\"reflect_rays\":%llu,\"refract_rays\":%llu,\"tir_events\":%llu,"
            "\"shadow_rays\":%llu,\"lmm_points\":%llu,\"lmm_full_points\":%llu,\"lmm_certified_points\":%llu,\"node_tests\":%llu,\"nodes\":%llu,\"sealed_nodes\":%llu,\"dense_nodes\":%llu,"
            "\"mesh_bytes\":%zu,\"dense_bytes\":%zu,\"grid_bytes\":%zu,\"mean_m\":%.4f,"
            "\"fallback_share\":%.6f,\"grid_ms\":%.3f,\"mesh_init_ms\":%.3f,\"mesh_compute_ms\":%.3f,"
            "\"build_ms\":%.3f,\"render_ms\":%.3f,\"light_radius\":%g,\"light_samples\":%u}\n",
            stem(scene_path).c_str(), opt.method == Method::lmm ? "lmm" : "rrta",
            opt.path == Path::simd ? "simd" : "reference",
            opt.path == Path::simd ? detail::simd_arch_name() : "double",
            opt.path == Path::simd ? detail::simd_lanes() : 1, W, H, opt.threads,
            (unsigned long long)s.eye_rays, (unsigned long long)s.eye_hit_rays,
            (unsigned long long)s.reflect_rays, (unsigned long long)s.refract_rays,
            (unsigned long long)s.tir_events, (unsigned long long)s.shadow_rays,
            (unsigned long long)s.lmm_points, (unsigned long long)s.lmm_full_points,
            (unsigned long long)s.lmm_certified_points,
            (unsigned long long)s.node_tests, (unsigned long long)prep.mesh.stored_nodes,
            (unsigned long long)prep.mesh.sealed_nodes, (unsigned long long)prep.mesh.dense_nodes, prep.mesh.bytes, prep.mesh.dense_bytes,
            prep.grid.bytes, mean_m, fallback, prep.grid_ms, prep.mesh_init_ms,
            prep.mesh_compute_ms, prep.mesh_init_ms + prep.mesh_compute_ms, frame.render_ms,
            double(opt.light_radius), opt.light_samples);
    }
    return 0;
}
