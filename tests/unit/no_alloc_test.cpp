// The library never allocates (lmm/render.h: "the library spawns no threads and never
// allocates"): every global operator new / new[] / delete form of this test binary is replaced
// by a counting version, and the count is armed only around library calls made with memory
// this test allocated beforehand (host::run would allocate itself, so it is not used here).
//
// malloc, calloc and realloc cannot be replaced portably (glibc allows it, other C libraries
// do not), so direct C allocation is checked instead on the symbol table: the last test reads
// `nm -C` of liblmm.a ($LMM_ARCHIVE, default build-make/liblmm.a) and fails on any undefined reference to malloc, calloc,
// realloc, operator new or __cxa_throw (the library is built with -fno-exceptions).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "lmm/grid.h"
#include "lmm/light_mesh.h"
#include "lmm/render.h"
#include "test_support.h"

namespace {

std::atomic<bool> g_armed{false};
std::atomic<long> g_news{0};

void* counted_alloc(std::size_t n, std::size_t align) {
    if (g_armed.load(std::memory_order_relaxed)) g_news.fetch_add(1, std::memory_order_relaxed);
    if (n == 0) n = 1;
    void* p = nullptr;
    if (align <= alignof(std::max_align_t)) p = std::malloc(n);
    else if (posix_memalign(&p, align, n) != 0) p = nullptr;
    return p;
}

void* counted_alloc_or_throw(std::size_t n, std::size_t align) {
    void* p = counted_alloc(n, align);
    if (!p) throw std::bad_alloc();
    return p;
}

// Counts allocations only between arm() and the returned count.
void arm() {
    g_news.store(0);
    g_armed.store(true);
}
long disarm() {
    g_armed.store(false);
    return g_news.load();
}

}  // namespace

// Every replaceable allocation and deallocation function ([new.delete]).
void* operator new(std::size_t n) { return counted_alloc_or_throw(n, 0); }
void* operator new[](std::size_t n) { return counted_alloc_or_throw(n, 0); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n, 0); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted_alloc(n, 0); }
void* operator new(std::size_t n, std::align_val_t a) {
    return counted_alloc_or_throw(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
    return counted_alloc_or_throw(n, std::size_t(a));
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
    return counted_alloc(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
    return counted_alloc(n, std::size_t(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
    std::free(p);
}

namespace lmm {
namespace {

// The counter works: an armed std::vector allocation is seen.
TEST(NoAlloc, CounterSeesAnAllocation) {
    arm();
    std::vector<int>* v = new std::vector<int>(100);
    const long n = disarm();
    delete v;
    EXPECT_GE(n, 2);
}

// Grid, light mesh and every render mode in both paths, each library call armed on its own.
void check_scene(const char* name, uint32_t w, uint32_t h) {
    nff::NffScene nff;
    ASSERT_TRUE(test::load_scene(name, &nff));
    nff.camera.width = w;
    nff.camera.height = h;
    const SceneDesc sc = nff.desc();
    for (Path path : {Path::reference, Path::simd}) {
        const char* pname = path == Path::simd ? "simd" : "reference";
        GridParams gp;
        gp.precision = path == Path::reference ? Precision::f64 : Precision::f32;
        Diagnostic d;
        size_t gbytes = 0;
        arm();
        Status st = grid_required_bytes(sc, gp, &gbytes, &d);
        EXPECT_EQ(disarm(), 0) << name << " " << pname << ": grid_required_bytes allocated";
        ASSERT_EQ(st, Status::ok) << d.message;
        test::CanaryBuffer gmem(gbytes);
        Grid grid;
        arm();
        st = grid_build(sc, gp, gmem.data(), gbytes, &grid, &d);
        EXPECT_EQ(disarm(), 0) << name << " " << pname << ": grid_build allocated";
        ASSERT_EQ(st, Status::ok) << d.message;

        LightMeshParams lp;
        lp.h = 0.3f, lp.ki = 2.0f;
        size_t mbytes = 0;
        arm();
        st = light_mesh_required_bytes(sc, grid, lp, &mbytes, &d);
        EXPECT_EQ(disarm(), 0) << name << " " << pname << ": light_mesh_required_bytes allocated";
        ASSERT_EQ(st, Status::ok) << d.message;
        test::CanaryBuffer mmem(mbytes);
        LightMesh mesh;
        arm();
        st = light_mesh_init(sc, grid, lp, mmem.data(), mbytes, &mesh, &d);
        EXPECT_EQ(disarm(), 0) << name << " " << pname << ": light_mesh_init allocated";
        ASSERT_EQ(st, Status::ok) << d.message;
        // And in the three calls a job system makes, over two ranges.
        uint32_t candidates = 0;
        arm();
        st = light_mesh_init_begin(sc, grid, lp, mmem.data(), mbytes, &candidates, &d);
        if (st == Status::ok)
            st = light_mesh_init_bricks(sc, grid, mmem.data(), 0, candidates / 2, &d);
        if (st == Status::ok)
            st = light_mesh_init_bricks(sc, grid, mmem.data(), candidates / 2, candidates, &d);
        if (st == Status::ok) st = light_mesh_init_end(sc, grid, mmem.data(), &mesh, &d);
        EXPECT_EQ(disarm(), 0) << name << " " << pname
                               << ": light_mesh_init_begin / bricks / end allocated";
        ASSERT_EQ(st, Status::ok) << d.message;
        arm();
        st = light_mesh_compute(sc, grid, mesh, path, 0, mesh.brick_count, &d);
        EXPECT_EQ(disarm(), 0) << name << " " << pname << ": light_mesh_compute allocated";
        ASSERT_EQ(st, Status::ok) << d.message;

        std::vector<float> rgb(size_t(w) * h * 3);
        for (Method m : {Method::rrta, Method::lmm})
            for (bool spd : {false, true})
                for (bool shortcuts : {true, false}) {
                    RenderParams rp;
                    rp.method = m, rp.path = path, rp.spd_corners = spd;
                    rp.lmm_shortcuts = shortcuts;
                    // RRTA has no shortcuts to switch off: that variant samples area lights.
                    const bool area = m == Method::rrta && !shortcuts;
                    if (area) rp.light_radius = 0.5f, rp.light_samples = 4;
                    const size_t sbytes = render_scratch_bytes(sc, rp);
                    test::CanaryBuffer scratch(sbytes ? sbytes : 1);
                    RayStats stats;
                    arm();
                    st = render_rows(sc, grid, &mesh, rp, 0, h, rgb.data(), scratch.data(), sbytes,
                                     &stats, &d);
                    // A failing call formats its message without allocating, too.
                    RenderParams bad = rp;
                    bad.max_depth = 0;
                    const Status st_bad = render_rows(sc, grid, &mesh, bad, 0, h, rgb.data(),
                                                      scratch.data(), sbytes, &stats, &d);
                    const long n = disarm();
                    EXPECT_EQ(n, 0) << name << " " << pname << " "
                                    << (m == Method::lmm ? "lmm" : "rrta") << (spd ? " spd" : "")
                                    << (shortcuts ? "" : area ? " area light" : " literal")
                                    << ": render_rows allocated";
                    EXPECT_EQ(st, Status::ok) << d.message;
                    EXPECT_EQ(st_bad, Status::invalid_argument);
                    EXPECT_GT(stats.eye_rays, 0u);
                    EXPECT_TRUE(scratch.tail_intact());
                }
        EXPECT_TRUE(gmem.tail_intact());
        EXPECT_TRUE(mmem.tail_intact());
    }
}

TEST(NoAlloc, PaperSceneFig1) { check_scene("fig1.nff", 64, 48); }
TEST(NoAlloc, SpdSceneTetra) { check_scene("tetra.nff", 48, 48); }

// The symbol table of the library archive: no C heap, no operator new, no exception throw.
TEST(NoAlloc, ArchiveReferencesNoAllocatorOrThrow) {
    // The build that runs the tests names its archive (make and ctest set LMM_ARCHIVE).
    const char* env = std::getenv("LMM_ARCHIVE");
    const std::string archive =
        env && *env ? std::string(env) : test::source_dir() + "/build-make/liblmm.a";
    if (FILE* f = std::fopen(archive.c_str(), "rb")) std::fclose(f);
    else GTEST_SKIP() << archive << " not found (set LMM_ARCHIVE to liblmm.a)";
    FILE* p = popen(("nm -C '" + archive + "' 2>/dev/null").c_str(), "r");
    if (!p) GTEST_SKIP() << "cannot run nm";
    std::string out;
    char buf[4096];
    while (size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    const int rc = pclose(p);
    if (rc != 0 || out.empty()) GTEST_SKIP() << "nm failed or printed nothing";
    const char* forbidden[] = {"malloc", "calloc", "realloc", "operator new", "__cxa_throw"};
    size_t pos = 0, undefined = 0;
    while (pos < out.size()) {
        size_t end = out.find('\n', pos);
        if (end == std::string::npos) end = out.size();
        const std::string line = out.substr(pos, end - pos);
        pos = end + 1;
        // Undefined symbols: "                 U name".
        const size_t u = line.find(" U ");
        if (u == std::string::npos) continue;
        ++undefined;
        const std::string sym = line.substr(u + 3);
        for (const char* f : forbidden)
            EXPECT_EQ(sym.find(f), std::string::npos) << "liblmm.a references " << sym;
    }
    EXPECT_GT(undefined, 0u) << "no undefined symbols at all: nm output not understood";
}

}  // namespace
}  // namespace lmm
