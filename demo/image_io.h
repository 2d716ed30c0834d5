// Image files of the demo and tests (SPEC section 5): PNG for viewing (linear radiance clamped
// to [0, 1], sRGB transfer function, 8 bits, via libpng) and PFM for exact float comparisons.
// Images in memory are interleaved linear RGB floats, `width * height * 3` of them, row 0 at
// the top (SPEC section 1: row 0 lies towards +up). Functions return false and set `*err`
// (when not null) instead of throwing.
#pragma once
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace lmm::img {

/// Linear value to an 8-bit sRGB code: clamp to [0, 1] (NaN gives 0), IEC 61966-2-1 transfer
/// function, round to nearest.
uint8_t linear_to_srgb8(float linear);

/// Writes an 8-bit sRGB PNG of linear RGB data.
bool write_png(const std::string& path, int w, int h, const float* rgb_linear, std::string* err);

/// Reads any PNG as 8-bit sRGB RGB (libpng converts other formats), row 0 at the top.
bool read_png_srgb8(const std::string& path, int* w, int* h, std::vector<uint8_t>* rgb,
                    std::string* err);

/// Writes a binary colour PFM ("PF", scale -1 = little-endian). PFM stores the bottom row
/// first, so rows are written in reverse order.
bool write_pfm(const std::string& path, int w, int h, const float* rgb_linear, std::string* err);

/// Reads a PFM, colour ("PF") or grey ("Pf", copied into all three channels), either byte
/// order, and returns it with row 0 at the top. The scale's magnitude is not applied.
bool read_pfm(const std::string& path, int* w, int* h, std::vector<float>* rgb, std::string* err);

/// A borrowed linear RGB image.
struct ImageView {
    int width = 0;
    int height = 0;
    const float* rgb = nullptr;
};

/// Tiles images into a sheet of `cols` columns (rows as needed), left to right then top to
/// bottom. Every cell has the size of the largest image; an image sits in its cell's top-left
/// corner. Cells are `gap` pixels apart, and the gaps and unused cell area take `gap_rgb`
/// (linear). There is no outer border.
bool tile_images(const std::vector<ImageView>& images, int cols, int gap,
                 const std::array<float, 3>& gap_rgb, int* sheet_w, int* sheet_h,
                 std::vector<float>* sheet, std::string* err);

/// tile_images() written as a PNG, for figure sheets.
bool write_side_by_side(const std::string& path, const std::vector<ImageView>& images, int cols,
                        int gap, const std::array<float, 3>& gap_rgb, std::string* err);

}  // namespace lmm::img
