// Error of an image against a reference, the four measures of SPEC section 5.
#pragma once
#include <cstddef>
#include <cstdint>

namespace lmm::img {

struct ImageError {
    double rmse = 0;             // over all channels of the linear values
    double max_abs = 0;          // largest |a - b| of any channel, linear
    double psnr_db = 0;          // on values clamped to [0, 1], peak 1; +inf when they agree
    double bad_pixel_share = 0;  // pixels whose 8-bit sRGB codes differ by more than 1 in a channel
};

/// Compares image `a` with reference `b`, both interleaved linear RGB of `pixel_count` pixels.
/// With `pixel_mask` (one byte per pixel), only pixels whose mask is not 0 count; when no pixel
/// counts, every measure is 0 and the PSNR +inf. A NaN in a counted channel makes rmse and
/// max_abs NaN, so it cannot pass a threshold unnoticed.
ImageError compare_images(const float* a, const float* b, size_t pixel_count,
                          const uint8_t* pixel_mask = nullptr);

}  // namespace lmm::img
