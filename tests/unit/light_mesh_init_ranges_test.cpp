// light_mesh_init in three calls (begin, bricks over ranges, end), as a job system splits it:
// the block it leaves is byte for byte light_mesh_init's, whatever the ranges and threads; a
// missing, repeated or foreign range is refused by name; and the size query covers the
// candidates' scratch where it, not the mesh, is the larger.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "test_support.h"

namespace lmm {
namespace {

struct Case {
    std::string name;
    nff::NffScene nff;
    Precision precision;
    LightMeshParams lp;
};

TEST(LightMeshInitRanges, RangesOnThreadsGiveTheOneCallBlock) {
    std::vector<Case> cases;
    for (const char* file : {"fig1.nff", "fig5.nff", "balls.nff", "gears.nff"})
        for (Precision p : {Precision::f32, Precision::f64}) {
            Case c;
            c.name = std::string(file) + (p == Precision::f32 ? " f32" : " f64");
            ASSERT_TRUE(test::load_scene(file, &c.nff));
            c.precision = p;
            c.lp.h = std::string(file) == "fig1.nff" ? 0.1f : 0.3f;
            c.lp.cull_unseen_sides = p == Precision::f64;
            cases.push_back(std::move(c));
        }
    std::mt19937 rng(7);
    for (const Case& c : cases) {
        const SceneDesc s = c.nff.desc();
        test::BuiltGrid grid;
        ASSERT_TRUE(test::build_grid(s, c.precision, &grid)) << c.name;
        size_t n = 0;
        Diagnostic d;
        ASSERT_EQ(light_mesh_required_bytes(s, grid.grid, c.lp, &n, &d), Status::ok);
        // light_mesh_init's block, then the three calls in the same memory (the header holds
        // pointers into it) filled with stale bytes: the result must not depend on them.
        test::CanaryBuffer buf(n);
        std::memset(buf.data(), 0, n);
        LightMesh want;
        ASSERT_EQ(light_mesh_init(s, grid.grid, c.lp, buf.data(), n, &want, &d), Status::ok)
            << c.name << ": " << d.message;
        const std::vector<unsigned char> block(buf.data(), buf.data() + want.bytes);
        std::memset(buf.data(), 0x5c, n);
        uint32_t count = 0;
        ASSERT_EQ(light_mesh_init_begin(s, grid.grid, c.lp, buf.data(), n, &count, &d),
                  Status::ok)
            << c.name << ": " << d.message;
        EXPECT_GE(uint64_t(count), uint64_t(want.brick_count)) << c.name;
        // Ranges of random lengths, taken by two threads from the back and the front.
        std::vector<uint32_t> cut{0, count};
        for (int k = 0; k < 9; ++k) cut.push_back(uint32_t(rng() % (count + 1)));
        std::sort(cut.begin(), cut.end());
        const size_t ranges = cut.size() - 1;
        bool ok[2] = {true, true};
        auto work = [&](int t) {
            for (size_t r = 0; r < ranges; ++r) {
                const size_t i = t == 0 ? r : ranges - 1 - r;
                if (i % 2 != size_t(t)) continue;
                Diagnostic dd;
                if (light_mesh_init_bricks(s, grid.grid, buf.data(), cut[i], cut[i + 1], &dd) !=
                    Status::ok)
                    ok[t] = false;
            }
        };
        std::thread other(work, 1);
        work(0);
        other.join();
        EXPECT_TRUE(ok[0] && ok[1]) << c.name;
        LightMesh got;
        ASSERT_EQ(light_mesh_init_end(s, grid.grid, buf.data(), &got, &d), Status::ok)
            << c.name << ": " << d.message;
        EXPECT_TRUE(buf.tail_intact()) << c.name;
        EXPECT_EQ(got.bytes, want.bytes) << c.name;
        EXPECT_EQ(got.stored_nodes, want.stored_nodes) << c.name;
        EXPECT_EQ(got.sealed_nodes, want.sealed_nodes) << c.name;
        EXPECT_EQ(got.brick_count, want.brick_count) << c.name;
        EXPECT_LE(got.bytes, n) << c.name;
        EXPECT_EQ(std::memcmp(block.data(), buf.data(), got.bytes), 0)
            << c.name << ": the block differs from light_mesh_init's";
    }
}

class LightMeshInitMisuse : public ::testing::Test {
protected:
    void SetUp() override {
        ASSERT_TRUE(test::load_scene("fig1.nff", &nff));
        scene = nff.desc();
        ASSERT_TRUE(test::build_grid(scene, Precision::f32, &grid));
        Diagnostic d;
        ASSERT_EQ(light_mesh_required_bytes(scene, grid.grid, lp, &n, &d), Status::ok);
        mem.assign(n + memory_alignment, 0);
        const uintptr_t p = reinterpret_cast<uintptr_t>(mem.data());
        block = mem.data() + (memory_alignment - p % memory_alignment) % memory_alignment;
    }
    uint32_t begin() {
        uint32_t count = 0;
        Diagnostic d;
        EXPECT_EQ(light_mesh_init_begin(scene, grid.grid, lp, block, n, &count, &d), Status::ok)
            << d.message;
        return count;
    }
    nff::NffScene nff;
    SceneDesc scene;
    test::BuiltGrid grid;
    LightMeshParams lp;
    size_t n = 0;
    std::vector<unsigned char> mem;
    unsigned char* block = nullptr;
};

TEST_F(LightMeshInitMisuse, MissingOrRepeatedRangesAreRefusedAtEnd) {
    const uint32_t count = begin();
    ASSERT_GT(count, 2u);
    Diagnostic d;
    LightMesh m;
    ASSERT_EQ(light_mesh_init_bricks(scene, grid.grid, block, 0, count - 1, &d), Status::ok);
    EXPECT_EQ(light_mesh_init_end(scene, grid.grid, block, &m, &d), Status::invalid_argument);
    EXPECT_NE(std::string(d.message).find(std::to_string(count - 1) + " of " +
                                          std::to_string(count)),
              std::string::npos)
        << d.message;
    // The last candidate, then one again: one too many.
    ASSERT_EQ(light_mesh_init_bricks(scene, grid.grid, block, count - 1, count, &d), Status::ok);
    ASSERT_EQ(light_mesh_init_bricks(scene, grid.grid, block, 0, 1, &d), Status::ok);
    EXPECT_EQ(light_mesh_init_end(scene, grid.grid, block, &m, &d), Status::invalid_argument);
    EXPECT_NE(std::string(d.message).find(std::to_string(count + 1) + " of "), std::string::npos)
        << d.message;
}

TEST_F(LightMeshInitMisuse, RangesBeyondTheCandidatesAndBlocksWithNoInitAreRefused) {
    Diagnostic d;
    LightMesh m;
    // No begin: the block holds no plan.
    EXPECT_EQ(light_mesh_init_bricks(scene, grid.grid, block, 0, 1, &d), Status::invalid_argument);
    EXPECT_NE(std::string(d.message).find("light_mesh_init_begin"), std::string::npos);
    EXPECT_EQ(light_mesh_init_end(scene, grid.grid, block, &m, &d), Status::invalid_argument);
    EXPECT_EQ(light_mesh_init_bricks(scene, grid.grid, nullptr, 0, 1, &d),
              Status::invalid_argument);
    const uint32_t count = begin();
    EXPECT_EQ(light_mesh_init_bricks(scene, grid.grid, block, 0, count + 1, &d),
              Status::out_of_range);
    EXPECT_NE(std::string(d.message).find(std::to_string(count) + " candidate"),
              std::string::npos)
        << d.message;
    EXPECT_EQ(light_mesh_init_bricks(scene, grid.grid, block, 3, 2, &d), Status::out_of_range);
    EXPECT_EQ(light_mesh_init_begin(scene, grid.grid, lp, block, n, nullptr, &d),
              Status::invalid_argument);
    // Another scene's light count, and the other precision's grid.
    SceneDesc two = scene;
    std::vector<PointLight> lights(scene.lights, scene.lights + scene.light_count);
    lights.push_back(lights[0]);
    two.lights = lights.data(), two.light_count = uint32_t(lights.size());
    EXPECT_EQ(light_mesh_init_bricks(two, grid.grid, block, 0, 1, &d), Status::invalid_argument);
    EXPECT_NE(std::string(d.message).find("lights"), std::string::npos) << d.message;
    test::BuiltGrid g64;
    ASSERT_TRUE(test::build_grid(scene, Precision::f64, &g64));
    EXPECT_EQ(light_mesh_init_end(scene, g64.grid, block, &m, &d), Status::invalid_argument);
    // Once ended, the plan is gone: the block is a mesh.
    ASSERT_EQ(light_mesh_init_bricks(scene, grid.grid, block, 0, count, &d), Status::ok);
    ASSERT_EQ(light_mesh_init_end(scene, grid.grid, block, &m, &d), Status::ok) << d.message;
    EXPECT_EQ(light_mesh_init_end(scene, grid.grid, block, &m, &d), Status::invalid_argument);
}

// A long thin triangle across the scene's diagonal: its box holds many bricks, the triangle a
// thin layer of them, so the candidates' masks (8 bytes each) outweigh the mesh. The size
// query covers them; one byte less fails with the same count, the size query's bytes succeed.
TEST(LightMeshInitScratch, SizeQueryCoversCandidatesWhereTheyOutweighTheMesh) {
    test::SceneBuilder sb;
    const uint32_t m = sb.material(0.8f);
    sb.triangle({-5, -5, -5}, {5, 5, 5}, {5.1f, 5, 5}, m);
    sb.sphere({0, 0, 8}, 0.5f, m);
    sb.light({0, 20, 0});
    sb.camera = {{0, 0, 30}, {0, 0, 0}, {0, 1, 0}, 45.0f, 32, 24};
    const SceneDesc s = sb.desc();
    test::BuiltGrid grid;
    ASSERT_TRUE(test::build_grid(s, Precision::f32, &grid));
    LightMeshParams lp;
    lp.h = 0.1f, lp.ki = 2.0f;
    size_t n = 0;
    Diagnostic d;
    ASSERT_EQ(light_mesh_required_bytes(s, grid.grid, lp, &n, &d), Status::ok);
    {
        test::CanaryBuffer buf(n - 1);
        LightMesh mesh;
        EXPECT_EQ(light_mesh_init(s, grid.grid, lp, buf.data(), n - 1, &mesh, &d),
                  Status::buffer_too_small);
        EXPECT_EQ(d.bytes_needed, n);
        EXPECT_TRUE(buf.tail_intact());
    }
    test::CanaryBuffer buf(n);
    LightMesh mesh;
    ASSERT_EQ(light_mesh_init(s, grid.grid, lp, buf.data(), n, &mesh, &d), Status::ok)
        << d.message;
    EXPECT_TRUE(buf.tail_intact());
    EXPECT_LT(mesh.bytes, n) << "the scratch should outweigh the mesh in this scene";
    uint32_t count = 0;
    ASSERT_EQ(light_mesh_init_begin(s, grid.grid, lp, buf.data(), n, &count, &d), Status::ok);
    EXPECT_GT(size_t(count) * 8, mesh.bytes);
}

}  // namespace
}  // namespace lmm
