// Sums run in double so a 16-megapixel image of float errors keeps its small terms.
#include "image_metrics.h"

#include <cmath>
#include <cstdlib>
#include <limits>

#include "image_io.h"

namespace lmm::img {

namespace {

double clamp01(float v) {
    if (!(v > 0.0f)) return 0.0;  // NaN counts as 0, as in the PNG the viewer sees
    return v >= 1.0f ? 1.0 : double(v);
}

}  // namespace

ImageError compare_images(const float* a, const float* b, size_t pixel_count,
                          const uint8_t* pixel_mask) {
    ImageError e;
    double sum_sq = 0, sum_sq_clamped = 0;
    size_t counted = 0, bad = 0;
    bool saw_nan = false;
    for (size_t p = 0; p < pixel_count; ++p) {
        if (pixel_mask != nullptr && pixel_mask[p] == 0) continue;
        ++counted;
        bool is_bad = false;
        for (size_t c = 0; c < 3; ++c) {
            const float va = a[p * 3 + c], vb = b[p * 3 + c];
            const double d = double(va) - double(vb);
            if (std::isnan(d)) saw_nan = true;
            sum_sq += d * d;
            if (std::fabs(d) > e.max_abs) e.max_abs = std::fabs(d);
            const double dc = clamp01(va) - clamp01(vb);
            sum_sq_clamped += dc * dc;
            is_bad |= std::abs(int(linear_to_srgb8(va)) - int(linear_to_srgb8(vb))) > 1;
        }
        bad += is_bad ? 1 : 0;
    }
    if (counted == 0) {
        e.psnr_db = std::numeric_limits<double>::infinity();
        return e;
    }
    const double samples = double(counted) * 3.0;
    e.rmse = std::sqrt(sum_sq / samples);
    if (saw_nan) e.max_abs = std::numeric_limits<double>::quiet_NaN();
    const double mse_clamped = sum_sq_clamped / samples;
    e.psnr_db =
        mse_clamped > 0 ? -10.0 * std::log10(mse_clamped) : std::numeric_limits<double>::infinity();
    e.bad_pixel_share = double(bad) / double(counted);
    return e;
}

}  // namespace lmm::img
