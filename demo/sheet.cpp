// lmm-sheet: tiles PFM images (as written by lmm-demo) into one PNG figure sheet.
//
//   lmm-sheet [--scale N] [--gap G] OUT.png COLS IN1.pfm [IN2.pfm ...]
//
// Images go left to right, then top to bottom, COLS per row (image_io.h tile_images()).
// --scale N shrinks every input by the integer factor N with a box filter (mean of each N x N
// block of linear radiance; a partial block at the right or bottom edge averages the pixels it
// has) before tiling. --gap G puts G pixels of white between cells (default 4). One input with
// COLS = 1 just converts a PFM to a (scaled) PNG.
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "image_io.h"

namespace {

const char* usage =
    "usage: lmm-sheet [--scale N] [--gap G] OUT.png COLS IN1.pfm [IN2.pfm ...]\n"
    "  COLS       images per row of the sheet\n"
    "  --scale N  box-filter every input down by the whole factor N (default 1)\n"
    "  --gap G    pixels between cells, white (default 4)\n";

bool parse_int(const char* name, const char* s, long lo, long hi, int* out) {
    if (!s) {
        std::fprintf(stderr, "lmm-sheet: %s needs a value\n", name);
        return false;
    }
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(s, &end, 10);
    if (end == s || *end != '\0' || errno == ERANGE || v < lo || v > hi) {
        std::fprintf(stderr, "lmm-sheet: %s '%s' is not a whole number in [%ld, %ld]\n", name,
                     s, lo, hi);
        return false;
    }
    *out = int(v);
    return true;
}

struct Image {
    int w = 0, h = 0;
    std::vector<float> rgb;
};

// Box filter by the whole factor n (n >= 1); output size is ceil(w / n) x ceil(h / n).
Image downscale(const Image& in, int n) {
    if (n == 1) return in;
    Image out;
    out.w = (in.w + n - 1) / n;
    out.h = (in.h + n - 1) / n;
    out.rgb.assign(size_t(out.w) * size_t(out.h) * 3, 0.0f);
    for (int oy = 0; oy < out.h; ++oy) {
        for (int ox = 0; ox < out.w; ++ox) {
            double sum[3] = {0, 0, 0};
            int count = 0;
            for (int y = oy * n; y < in.h && y < (oy + 1) * n; ++y) {
                for (int x = ox * n; x < in.w && x < (ox + 1) * n; ++x) {
                    const float* p = &in.rgb[(size_t(y) * size_t(in.w) + size_t(x)) * 3];
                    for (int c = 0; c < 3; ++c) sum[c] += double(p[c]);
                    ++count;
                }
            }
            float* q = &out.rgb[(size_t(oy) * size_t(out.w) + size_t(ox)) * 3];
            for (int c = 0; c < 3; ++c) q[c] = float(sum[c] / count);
        }
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    int scale = 1, gap = 4;
    std::vector<const char*> pos;
    for (int i = 1; i < argc; ++i) {
        const char* a = argv[i];
        const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
        if (!std::strcmp(a, "--help") || !std::strcmp(a, "-h")) {
            std::fputs(usage, stdout);
            return 0;
        } else if (!std::strcmp(a, "--scale")) {
            if (!parse_int("--scale", v, 1, 64, &scale)) return 2;
            ++i;
        } else if (!std::strcmp(a, "--gap")) {
            if (!parse_int("--gap", v, 0, 1000, &gap)) return 2;
            ++i;
        } else if (a[0] == '-' && a[1] != '\0') {
            std::fprintf(stderr, "lmm-sheet: unknown option '%s'\n%s", a, usage);
            return 2;
        } else {
            pos.push_back(a);
        }
    }
    if (pos.size() < 3) {
        std::fputs(usage, stderr);
        return 2;
    }
    const std::string out_path = pos[0];
    int cols = 0;
    if (!parse_int("COLS", pos[1], 1, 1000, &cols)) return 2;

    std::vector<Image> images;
    std::string err;
    for (size_t k = 2; k < pos.size(); ++k) {
        Image im;
        if (!lmm::img::read_pfm(pos[k], &im.w, &im.h, &im.rgb, &err)) {
            std::fprintf(stderr, "lmm-sheet: %s\n", err.c_str());
            return 1;
        }
        images.push_back(downscale(im, scale));
    }
    std::vector<lmm::img::ImageView> views;
    for (const Image& im : images) views.push_back({im.w, im.h, im.rgb.data()});
    const std::array<float, 3> white = {1.0f, 1.0f, 1.0f};
    if (!lmm::img::write_side_by_side(out_path, views, cols, gap, white, &err)) {
        std::fprintf(stderr, "lmm-sheet: %s\n", err.c_str());
        return 1;
    }
    return 0;
}
