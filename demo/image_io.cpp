// PNG through libpng's simplified API (png_image), which reports errors in a message instead
// of longjmp, and PFM by hand; both check every size before allocating.
#include "image_io.h"

#include <png.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace lmm::img {

namespace {

// Largest accepted side and pixel count: images far larger than any figure are taken for a
// corrupt header, and w * h * 3 * sizeof(float) stays well inside a size_t.
constexpr long max_side = 1 << 16;
constexpr long long max_pixels = 1LL << 28;

bool set_err(std::string* err, const std::string& message) {
    if (err != nullptr) *err = message;
    return false;
}

bool check_size(int w, int h, const void* data, std::string* err) {
    if (w < 1 || h < 1 || w > max_side || h > max_side || 1LL * w * h > max_pixels) {
        return set_err(err, "bad image size " + std::to_string(w) + " x " + std::to_string(h));
    }
    if (data == nullptr) return set_err(err, "no image data");
    return true;
}

bool host_is_little_endian() {
    const uint32_t one = 1;
    unsigned char b;
    std::memcpy(&b, &one, 1);
    return b == 1;
}

uint32_t byte_swap(uint32_t v) {
    return (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
}

}  // namespace

uint8_t linear_to_srgb8(float linear) {
    if (!(linear > 0.0f)) return 0;  // also NaN
    if (linear >= 1.0f) return 255;
    const double v = linear;
    const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
    return static_cast<uint8_t>(s * 255.0 + 0.5);
}

bool write_png(const std::string& path, int w, int h, const float* rgb_linear, std::string* err) {
    if (!check_size(w, h, rgb_linear, err)) return false;
    const size_t n = size_t(w) * size_t(h) * 3;
    std::vector<uint8_t> bytes(n);
    for (size_t i = 0; i < n; ++i) bytes[i] = linear_to_srgb8(rgb_linear[i]);
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    image.width = static_cast<png_uint_32>(w);
    image.height = static_cast<png_uint_32>(h);
    image.format = PNG_FORMAT_RGB;  // 8-bit channels mean sRGB-encoded in the simplified API
    if (!png_image_write_to_file(&image, path.c_str(), 0, bytes.data(), 0, nullptr)) {
        const std::string msg = image.message;
        png_image_free(&image);
        return set_err(err, path + ": cannot write PNG: " + msg);
    }
    return true;
}

bool read_png_srgb8(const std::string& path, int* w, int* h, std::vector<uint8_t>* rgb,
                    std::string* err) {
    if (w == nullptr || h == nullptr || rgb == nullptr) return set_err(err, "null output");
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str())) {
        const std::string msg = image.message;
        png_image_free(&image);
        return set_err(err, path + ": cannot read PNG: " + msg);
    }
    if (image.width > max_side || image.height > max_side ||
        1LL * image.width * image.height > max_pixels) {
        png_image_free(&image);
        return set_err(err, path + ": PNG too large");
    }
    image.format = PNG_FORMAT_RGB;
    std::vector<uint8_t> data(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, data.data(), 0, nullptr)) {
        const std::string msg = image.message;
        png_image_free(&image);
        return set_err(err, path + ": cannot decode PNG: " + msg);
    }
    *w = static_cast<int>(image.width);
    *h = static_cast<int>(image.height);
    *rgb = std::move(data);
    return true;
}

bool write_pfm(const std::string& path, int w, int h, const float* rgb_linear, std::string* err) {
    if (!check_size(w, h, rgb_linear, err)) return false;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr)
        return set_err(err, path + ": cannot open for writing: " + std::strerror(errno));
    bool ok = std::fprintf(f, "PF\n%d %d\n-1\n", w, h) > 0;
    const bool swap = !host_is_little_endian();
    std::vector<uint32_t> row(size_t(w) * 3);
    for (int y = h - 1; y >= 0 && ok; --y) {
        std::memcpy(row.data(), rgb_linear + size_t(y) * row.size(), row.size() * 4);
        if (swap) {
            for (uint32_t& v : row) v = byte_swap(v);
        }
        ok = std::fwrite(row.data(), 4, row.size(), f) == row.size();
    }
    if (std::fclose(f) != 0) ok = false;
    return ok || set_err(err, path + ": write error");
}

bool read_pfm(const std::string& path, int* w, int* h, std::vector<float>* rgb, std::string* err) {
    if (w == nullptr || h == nullptr || rgb == nullptr) return set_err(err, "null output");
    std::string data;
    {
        std::ifstream in(path, std::ios::binary);
        if (!in) return set_err(err, path + ": cannot open: " + std::strerror(errno));
        std::ostringstream buf;
        buf << in.rdbuf();
        data = std::move(buf).str();
    }
    // Header: "PF" or "Pf", width, height, scale, each followed by white space; the raster
    // starts right after the single white-space character that ends the scale.
    size_t pos = 0;
    auto token = [&](std::string* out) {
        while (pos < data.size() && std::isspace(static_cast<unsigned char>(data[pos]))) ++pos;
        const size_t b = pos;
        while (pos < data.size() && !std::isspace(static_cast<unsigned char>(data[pos]))) ++pos;
        *out = data.substr(b, pos - b);
        return pos > b && pos < data.size() && pos - b < 32;
    };
    std::string magic, ws, hs, ss;
    if (!token(&magic) || (magic != "PF" && magic != "Pf")) {
        return set_err(err, path + ": not a PFM file");
    }
    if (!token(&ws) || !token(&hs) || !token(&ss))
        return set_err(err, path + ": truncated PFM header");
    ++pos;
    char* end = nullptr;
    const long wl = std::strtol(ws.c_str(), &end, 10);
    const bool w_ok = *end == '\0';
    const long hl = std::strtol(hs.c_str(), &end, 10);
    const bool h_ok = *end == '\0';
    const double scale = std::strtod(ss.c_str(), &end);
    if (!w_ok || !h_ok || *end != '\0' || !std::isfinite(scale) || scale == 0) {
        return set_err(err, path + ": bad PFM header");
    }
    if (wl < 1 || hl < 1 || wl > max_side || hl > max_side || 1LL * wl * hl > max_pixels) {
        return set_err(err, path + ": bad PFM size " + ws + " x " + hs);
    }
    const size_t channels = magic == "PF" ? 3 : 1;
    const size_t width = size_t(wl), height = size_t(hl);
    if (data.size() - pos < width * height * channels * 4) {
        return set_err(err, path + ": PFM raster truncated");
    }
    // A negative scale means little-endian data.
    const bool swap = (scale < 0) != host_is_little_endian();
    std::vector<float> out(width * height * 3);
    for (size_t y = 0; y < height; ++y) {
        const size_t file_row = height - 1 - y;
        for (size_t x = 0; x < width; ++x) {
            for (size_t c = 0; c < 3; ++c) {
                const size_t src = pos + ((file_row * width + x) * channels + (c % channels)) * 4;
                uint32_t bits;
                std::memcpy(&bits, data.data() + src, 4);
                if (swap) bits = byte_swap(bits);
                std::memcpy(&out[(y * width + x) * 3 + c], &bits, 4);
            }
        }
    }
    *w = static_cast<int>(wl);
    *h = static_cast<int>(hl);
    *rgb = std::move(out);
    return true;
}

bool tile_images(const std::vector<ImageView>& images, int cols, int gap,
                 const std::array<float, 3>& gap_rgb, int* sheet_w, int* sheet_h,
                 std::vector<float>* sheet, std::string* err) {
    if (sheet_w == nullptr || sheet_h == nullptr || sheet == nullptr) {
        return set_err(err, "null output");
    }
    if (images.empty()) return set_err(err, "no images to tile");
    if (cols < 1 || gap < 0 || gap > max_side) return set_err(err, "bad columns or gap");
    int cell_w = 0, cell_h = 0;
    for (const ImageView& im : images) {
        if (!check_size(im.width, im.height, im.rgb, err)) return false;
        cell_w = std::max(cell_w, im.width);
        cell_h = std::max(cell_h, im.height);
    }
    const long long n = static_cast<long long>(images.size());
    const long long used_cols = std::min<long long>(cols, n);
    const long long rows = (n + cols - 1) / cols;
    const long long sw = used_cols * cell_w + (used_cols - 1) * gap;
    const long long sh = rows * cell_h + (rows - 1) * gap;
    if (sw > max_side || sh > max_side || sw * sh > max_pixels) {
        return set_err(err, "sheet too large");
    }
    std::vector<float> out(size_t(sw * sh) * 3);
    for (size_t i = 0; i < out.size(); i += 3) {
        out[i] = gap_rgb[0];
        out[i + 1] = gap_rgb[1];
        out[i + 2] = gap_rgb[2];
    }
    for (size_t k = 0; k < images.size(); ++k) {
        const ImageView& im = images[k];
        const size_t x0 = (k % size_t(cols)) * size_t(cell_w + gap);
        const size_t y0 = (k / size_t(cols)) * size_t(cell_h + gap);
        for (size_t y = 0; y < size_t(im.height); ++y) {
            std::memcpy(&out[((y0 + y) * size_t(sw) + x0) * 3], im.rgb + y * size_t(im.width) * 3,
                        size_t(im.width) * 3 * sizeof(float));
        }
    }
    *sheet_w = static_cast<int>(sw);
    *sheet_h = static_cast<int>(sh);
    *sheet = std::move(out);
    return true;
}

bool write_side_by_side(const std::string& path, const std::vector<ImageView>& images, int cols,
                        int gap, const std::array<float, 3>& gap_rgb, std::string* err) {
    int w = 0, h = 0;
    std::vector<float> sheet;
    return tile_images(images, cols, gap, gap_rgb, &w, &h, &sheet, err) &&
           write_png(path, w, h, sheet.data(), err);
}

}  // namespace lmm::img
