// Shared plumbing of the benchmark programs (lmm-bench, and the sweeps beside it): Markdown and
// CSV tables, medians over alternating repetitions, scene loading and render jobs, the machine
// description. Benchmarks report; they never fail on a missed target.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "nff_reader.h"
#include "render_job.h"

namespace lmm::bench {

// --- Output ----------------------------------------------------------------------------------

struct Table {
    std::string id;     // CSV file name without extension
    std::string title;  // Markdown heading
    std::vector<std::string> header;
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> notes;  // printed under the table
};

std::string fmt(const char* f, double v);
std::string fmt_u(unsigned long long v);
/// Prints the table as Markdown on stdout (and appends it to `md` when non-null).
void print_markdown(const Table& t, FILE* md = nullptr);
/// Writes DIR/<id>.csv; false (and a message on stderr) on failure.
bool write_csv(const std::string& dir, const Table& t);
/// mkdir -p; false (and a message on stderr) on failure.
bool ensure_dir(const std::string& dir);

// --- Measurement -----------------------------------------------------------------------------

double median(std::vector<double> v);

/// One measured configuration: run() performs it once and returns its metrics (milliseconds
/// or any other per-run number); the median of every metric is taken over the repetitions.
struct Config {
    std::string label;  // for progress
    std::function<std::vector<double>()> run;
};

/// Runs every configuration once to warm up, then `reps` rounds of all of them in turn
/// (A B C A B C ...), so that machine noise hits them alike. Returns medians[config][metric].
std::vector<std::vector<double>> measure(const std::string& what, const std::vector<Config>& cfgs,
                                         int reps);

/// Prints "<program>: msg" on stderr and exits 1 (benchmarks only; the library never does).
[[noreturn]] void die(const std::string& msg);
/// Program name used by die() and write_csv() messages.
void set_program_name(const char* name);

// --- Scenes and jobs -------------------------------------------------------------------------

/// $LMM_SOURCE_DIR/demo/scenes/ (LMM_SOURCE_DIR defaults to ".").
std::string scene_dir();
/// Reads demo/scenes/<name>; width/height override the file's resolution when non-zero.
nff::NffScene load(const std::string& name, uint32_t width = 0, uint32_t height = 0);
host::JobOptions job(Method method, Path path, int threads);
void prepare_or_die(const SceneDesc& scene, const host::JobOptions& o, host::Prepared* p);
void render_or_die(const SceneDesc& scene, const host::Prepared& p, const host::JobOptions& o,
                   host::Frame* f);
/// Eye + reflect + refract + shadow rays.
uint64_t total_rays(const RayStats& s);
std::string size_str(const nff::NffScene& s);
/// {1} or {1, all cores}.
std::vector<int> thread_counts();

/// Replaces the scene's first light by `n` lights of 1/n its RGB intensity each, evenly spaced
/// on a ring of radius `radius` around its position, in the plane through it perpendicular to
/// the camera's up.
void ring_lights(nff::NffScene* s, int n, double radius);

// --- Machine ---------------------------------------------------------------------------------

std::string cpu_model();
/// Prints the machine table (CPU, cores, SIMD arch and lanes, load, compiler, repetitions).
void print_machine(const char* program, int reps, bool quick, FILE* md = nullptr);

/// Parses a whole number in [lo, hi]; false when s is not one.
bool parse_int(const char* s, int lo, int hi, int* out);

// --- Command line ----------------------------------------------------------------------------

/// The options every benchmark program takes, so that `make bench BENCH_ARGS=...` can hand
/// the same ones to all of them: --help, --quick, --reps N, and the output folder as --out DIR
/// or --csv DIR (one option under two names).
struct CommonArgs {
    bool quick = false;
    int reps = 0;     // 0: not given (each program has its own default)
    std::string dir;  // empty: not given
};

/// What a program's own option parser says of argv[*i]: taken (it may advance *i over a value),
/// not one of its options, or bad (it has printed why).
enum class ArgStatus { taken, unknown, bad };
using OwnOptions = std::function<ArgStatus(int argc, char** argv, int* i)>;

/// Parses the whole command line: the common options into *args, any other argument through
/// `own` (when given). Returns -1 to go on, else the exit code: 0 after --help (usage printed),
/// 2 for an unknown argument or a bad value (a message naming it printed).
int parse_args(int argc, char** argv, const char* usage, CommonArgs* args,
               const OwnOptions& own = nullptr);

}  // namespace lmm::bench
