// Image files and error measures: PFM is bit exact and bottom-row-first on disk, PNG carries
// the expected sRGB codes, tiling places images and gaps, and compare_images gives the SPEC
// section 5 numbers on images whose errors are known by construction.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "image_io.h"
#include "image_metrics.h"

namespace lmm::img {
namespace {

std::string temp_path(const std::string& name) {
    return testing::TempDir() + "lmm_image_test_" + name;
}

std::string file_bytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

void write_bytes(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary);
    out << bytes;
}

std::string le_floats(const std::vector<float>& v) {
    std::string s;
    for (float f : v) {
        uint32_t b;
        std::memcpy(&b, &f, 4);
        for (int k = 0; k < 4; ++k) s += static_cast<char>((b >> (8 * k)) & 0xff);
    }
    return s;
}

std::string be_floats(const std::vector<float>& v) {
    std::string s;
    for (float f : v) {
        uint32_t b;
        std::memcpy(&b, &f, 4);
        for (int k = 3; k >= 0; --k) s += static_cast<char>((b >> (8 * k)) & 0xff);
    }
    return s;
}

// Inverse sRGB transfer function; encoding the result gives the code back.
float srgb8_to_linear(int code) {
    const double c = code / 255.0;
    return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

// ---- transfer function --------------------------------------------------------------------

TEST(ImageSrgb, KnownCodes) {
    EXPECT_EQ(linear_to_srgb8(0.0f), 0);
    EXPECT_EQ(linear_to_srgb8(1.0f), 255);
    EXPECT_EQ(linear_to_srgb8(0.5f), 188);       // 187.52
    EXPECT_EQ(linear_to_srgb8(0.18f), 118);      // 117.65
    EXPECT_EQ(linear_to_srgb8(0.001f), 3);       // linear segment: 12.92 * 0.001 * 255 = 3.29
    EXPECT_EQ(linear_to_srgb8(0.0031308f), 10);  // the segment joint, 10.31
    EXPECT_EQ(linear_to_srgb8(-0.5f), 0);
    EXPECT_EQ(linear_to_srgb8(7.0f), 255);
    EXPECT_EQ(linear_to_srgb8(std::numeric_limits<float>::quiet_NaN()), 0);
    EXPECT_EQ(linear_to_srgb8(std::numeric_limits<float>::infinity()), 255);
    for (int c = 0; c < 256; ++c) EXPECT_EQ(linear_to_srgb8(srgb8_to_linear(c)), c);
}

// ---- PFM ----------------------------------------------------------------------------------

TEST(ImagePfm, RoundTripIsBitExact) {
    const int w = 3, h = 2;
    const std::vector<float> rgb = {0.0f, 1.0f,   -2.5f, 1e-40f, 3.0e38f, 0.125f,
                                    7.0f, 0.333f, 1e-7f, -0.0f,  42.0f,   0.5f,
                                    9.0f, 8.0f,   7.0f,  6.0f,   5.0f,    4.0f};
    const std::string path = temp_path("rt.pfm");
    std::string err;
    ASSERT_TRUE(write_pfm(path, w, h, rgb.data(), &err)) << err;
    int rw = 0, rh = 0;
    std::vector<float> back;
    ASSERT_TRUE(read_pfm(path, &rw, &rh, &back, &err)) << err;
    EXPECT_EQ(rw, w);
    EXPECT_EQ(rh, h);
    ASSERT_EQ(back.size(), rgb.size());
    EXPECT_EQ(std::memcmp(back.data(), rgb.data(), rgb.size() * 4), 0);
    std::remove(path.c_str());
}

TEST(ImagePfm, FileIsLittleEndianBottomRowFirst) {
    const std::vector<float> rgb = {1, 2, 3, 4, 5, 6};  // 1 x 2: top pixel (1,2,3)
    const std::string path = temp_path("layout.pfm");
    std::string err;
    ASSERT_TRUE(write_pfm(path, 1, 2, rgb.data(), &err)) << err;
    const std::string header = "PF\n1 2\n-1\n";
    EXPECT_EQ(file_bytes(path), header + le_floats({4, 5, 6, 1, 2, 3}));
    std::remove(path.c_str());
}

TEST(ImagePfm, ReadsBigEndianAndGrey) {
    const std::string path = temp_path("be.pfm");
    write_bytes(path, "PF\n2 1\n1.0\n" + be_floats({1, 2, 3, 4, 5, 6}));
    int w = 0, h = 0;
    std::vector<float> rgb;
    std::string err;
    ASSERT_TRUE(read_pfm(path, &w, &h, &rgb, &err)) << err;
    EXPECT_EQ(rgb, (std::vector<float>{1, 2, 3, 4, 5, 6}));

    write_bytes(path, "Pf 1   2\n-1.0\n" + le_floats({0.25f, 0.75f}));
    ASSERT_TRUE(read_pfm(path, &w, &h, &rgb, &err)) << err;
    EXPECT_EQ(w, 1);
    EXPECT_EQ(h, 2);
    EXPECT_EQ(rgb, (std::vector<float>{0.75f, 0.75f, 0.75f, 0.25f, 0.25f, 0.25f}));
    std::remove(path.c_str());
}

TEST(ImagePfm, RejectsBadFiles) {
    const std::string path = temp_path("bad.pfm");
    int w = 0, h = 0;
    std::vector<float> rgb;
    std::string err;
    EXPECT_FALSE(read_pfm(temp_path("missing.pfm"), &w, &h, &rgb, &err));
    EXPECT_NE(err.find("cannot open"), std::string::npos) << err;
    write_bytes(path, "P6\n1 1\n255\nabc");
    EXPECT_FALSE(read_pfm(path, &w, &h, &rgb, &err));
    EXPECT_NE(err.find("not a PFM"), std::string::npos) << err;
    write_bytes(path, "PF\n2 2\n-1\n" + le_floats({1, 2, 3}));
    EXPECT_FALSE(read_pfm(path, &w, &h, &rgb, &err));
    EXPECT_NE(err.find("truncated"), std::string::npos) << err;
    write_bytes(path, "PF\n0 2\n-1\n" + le_floats({1, 2, 3}));
    EXPECT_FALSE(read_pfm(path, &w, &h, &rgb, &err));
    write_bytes(path, "PF\n1 1\nnan\n" + le_floats({1, 2, 3}));
    EXPECT_FALSE(read_pfm(path, &w, &h, &rgb, &err));
    EXPECT_FALSE(write_pfm(path, 0, 1, rgb.data(), &err));
    std::remove(path.c_str());
}

// ---- PNG ----------------------------------------------------------------------------------

TEST(ImagePng, WriteReadKnownSrgbCodes) {
    // 3 x 2; row 0 on top.
    const std::vector<float> rgb = {0.0f,  0.5f,  1.0f, 2.0f,  -1.0f, 0.18f, 0.001f, 0.214f, 0.04f,
                                    0.25f, 0.75f, 0.9f, 0.01f, 0.02f, 0.03f, 1.0f,   1.0f,   0.0f};
    const std::string path = temp_path("known.png");
    std::string err;
    ASSERT_TRUE(write_png(path, 3, 2, rgb.data(), &err)) << err;
    int w = 0, h = 0;
    std::vector<uint8_t> codes;
    ASSERT_TRUE(read_png_srgb8(path, &w, &h, &codes, &err)) << err;
    EXPECT_EQ(w, 3);
    EXPECT_EQ(h, 2);
    ASSERT_EQ(codes.size(), rgb.size());
    for (size_t i = 0; i < rgb.size(); ++i) EXPECT_EQ(codes[i], linear_to_srgb8(rgb[i])) << i;
    EXPECT_EQ(codes[1], 188);
    EXPECT_EQ(codes[3], 255);  // clamped
    EXPECT_EQ(codes[4], 0);    // clamped
    std::remove(path.c_str());
}

TEST(ImagePng, ReportsErrors) {
    std::string err;
    const float px[3] = {0, 0, 0};
    EXPECT_FALSE(write_png("/nonexistent-dir/x.png", 1, 1, px, &err));
    EXPECT_FALSE(err.empty());
    EXPECT_FALSE(write_png(temp_path("x.png"), 1, 0, px, &err));
    const std::string path = temp_path("notpng.png");
    write_bytes(path, "definitely not a PNG file");
    int w = 0, h = 0;
    std::vector<uint8_t> codes;
    EXPECT_FALSE(read_png_srgb8(path, &w, &h, &codes, &err));
    EXPECT_NE(err.find("cannot read PNG"), std::string::npos) << err;
    std::remove(path.c_str());
}

// ---- tiling -------------------------------------------------------------------------------

TEST(ImageTile, GridWithGapsAndCellPadding) {
    const std::vector<float> a(2 * 2 * 3, 0.5f);         // 2 x 2
    const std::vector<float> b = {0.25f, 0.25f, 0.25f};  // 1 x 1
    const std::vector<float> c(2 * 1 * 3, 1.0f);         // 2 x 1
    const std::array<float, 3> gap = {1, 0, 0};
    int w = 0, h = 0;
    std::vector<float> sheet;
    std::string err;
    ASSERT_TRUE(tile_images({{2, 2, a.data()}, {1, 1, b.data()}, {2, 1, c.data()}}, 2, 1, gap, &w,
                            &h, &sheet, &err))
        << err;
    // Two columns of 2-pixel cells and a 1-pixel gap: 5 wide; two rows: 5 high.
    ASSERT_EQ(w, 5);
    ASSERT_EQ(h, 5);
    auto px = [&](int x, int y) { return &sheet[(size_t(y) * size_t(w) + size_t(x)) * 3]; };
    EXPECT_EQ(px(0, 0)[0], 0.5f);
    EXPECT_EQ(px(1, 1)[2], 0.5f);
    EXPECT_EQ(px(2, 0)[0], 1.0f);  // column gap
    EXPECT_EQ(px(2, 0)[1], 0.0f);
    EXPECT_EQ(px(3, 0)[1], 0.25f);  // image b in the top-left of its cell
    EXPECT_EQ(px(4, 1)[0], 1.0f);   // rest of b's cell takes the gap colour
    EXPECT_EQ(px(0, 2)[0], 1.0f);   // row gap
    EXPECT_EQ(px(0, 3)[1], 1.0f);   // image c
    EXPECT_EQ(px(1, 4)[1], 0.0f);   // under c
    EXPECT_EQ(px(3, 3)[1], 0.0f);   // empty fourth cell
    EXPECT_FALSE(tile_images({}, 2, 1, gap, &w, &h, &sheet, &err));
    EXPECT_FALSE(tile_images({{2, 2, a.data()}}, 0, 1, gap, &w, &h, &sheet, &err));
}

TEST(ImageTile, SideBySidePng) {
    const std::vector<float> a(4 * 3 * 3, 0.5f);
    const std::string path = temp_path("sheet.png");
    std::string err;
    ASSERT_TRUE(write_side_by_side(path, {{4, 3, a.data()}, {4, 3, a.data()}, {4, 3, a.data()}}, 3,
                                   2, {0, 0, 0}, &err))
        << err;
    int w = 0, h = 0;
    std::vector<uint8_t> codes;
    ASSERT_TRUE(read_png_srgb8(path, &w, &h, &codes, &err)) << err;
    EXPECT_EQ(w, 3 * 4 + 2 * 2);
    EXPECT_EQ(h, 3);
    EXPECT_EQ(codes[0], 188);
    EXPECT_EQ(codes[4 * 3], 0);  // first gap column
    std::remove(path.c_str());
}

// ---- error measures -----------------------------------------------------------------------

TEST(ImageCompare, IdenticalImages) {
    const std::vector<float> a = {0.1f, 0.2f, 0.3f, 2.0f, -1.0f, 0.5f};
    const ImageError e = compare_images(a.data(), a.data(), 2);
    EXPECT_EQ(e.rmse, 0.0);
    EXPECT_EQ(e.max_abs, 0.0);
    EXPECT_TRUE(std::isinf(e.psnr_db) && e.psnr_db > 0);
    EXPECT_EQ(e.bad_pixel_share, 0.0);
}

TEST(ImageCompare, OneChannelOff) {
    // Four black pixels against a reference with one channel at 0.5: squared error 0.25 over
    // 12 channels, PSNR 10 log10(12 / 0.25), one bad pixel in four.
    std::vector<float> a(12, 0.0f), b(12, 0.0f);
    b[7] = 0.5f;
    const ImageError e = compare_images(a.data(), b.data(), 4);
    EXPECT_DOUBLE_EQ(e.rmse, std::sqrt(0.25 / 12));
    EXPECT_DOUBLE_EQ(e.max_abs, 0.5);
    EXPECT_NEAR(e.psnr_db, 10 * std::log10(48.0), 1e-12);
    EXPECT_DOUBLE_EQ(e.bad_pixel_share, 0.25);
}

TEST(ImageCompare, PsnrUsesClampedValuesRmseDoesNot) {
    const std::vector<float> a = {2.0f, 0.5f, -1.0f};
    const std::vector<float> b = {1.0f, 0.5f, 0.0f};
    const ImageError e = compare_images(a.data(), b.data(), 1);
    EXPECT_DOUBLE_EQ(e.rmse, std::sqrt(2.0 / 3));
    EXPECT_DOUBLE_EQ(e.max_abs, 1.0);
    EXPECT_TRUE(std::isinf(e.psnr_db));
    EXPECT_EQ(e.bad_pixel_share, 0.0);
}

TEST(ImageCompare, BadPixelNeedsMoreThanOneSrgbCode) {
    // Pixel 0 differs by one code in every channel, pixel 1 by two codes in one channel.
    const float c100 = srgb8_to_linear(100), c101 = srgb8_to_linear(101);
    const float c102 = srgb8_to_linear(102);
    const std::vector<float> a = {c100, c100, c100, c100, c100, c100};
    const std::vector<float> b = {c101, c101, c101, c100, c102, c100};
    EXPECT_DOUBLE_EQ(compare_images(a.data(), b.data(), 2).bad_pixel_share, 0.5);
}

TEST(ImageCompare, MaskSelectsPixels) {
    std::vector<float> a(12, 0.0f), b(12, 0.0f);
    b[7] = 0.5f;  // pixel 2
    const uint8_t skip_it[4] = {1, 1, 0, 1};
    ImageError e = compare_images(a.data(), b.data(), 4, skip_it);
    EXPECT_EQ(e.rmse, 0.0);
    EXPECT_EQ(e.max_abs, 0.0);
    EXPECT_TRUE(std::isinf(e.psnr_db));
    EXPECT_EQ(e.bad_pixel_share, 0.0);
    const uint8_t only_it[4] = {0, 0, 255, 0};
    e = compare_images(a.data(), b.data(), 4, only_it);
    EXPECT_DOUBLE_EQ(e.rmse, std::sqrt(0.25 / 3));
    EXPECT_DOUBLE_EQ(e.bad_pixel_share, 1.0);
    const uint8_t none[4] = {0, 0, 0, 0};
    e = compare_images(a.data(), b.data(), 4, none);
    EXPECT_EQ(e.rmse, 0.0);
    EXPECT_TRUE(std::isinf(e.psnr_db));
}

TEST(ImageCompare, NanIsNotHidden) {
    const std::vector<float> a = {std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f};
    const std::vector<float> b = {0.0f, 0.0f, 0.0f};
    const ImageError e = compare_images(a.data(), b.data(), 1);
    EXPECT_TRUE(std::isnan(e.rmse));
    EXPECT_TRUE(std::isnan(e.max_abs));
}

}  // namespace
}  // namespace lmm::img
