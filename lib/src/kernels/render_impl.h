// The render driver: eye rays for a range of rows, packet by packet along each row (lanes =
// neighbouring pixels; the last packet of a row is padded with masked-off lanes), or through
// the pixel corners in SPD mode. Camera per SPEC section 1.
#pragma once
#include <cmath>

#include "kernels/whitted.h"

namespace lmm::detail {

template <class S>
struct CameraFrame {
    Vec3<S> from, fwd, right, up;
    S spacing;  // s = 2 tan(angle/2) / (H - 1)
    S half_w, half_h;
};

template <class S>
CameraFrame<S> camera_frame(const Camera& c) {
    CameraFrame<S> f;
    f.from = Vec3<S>(S(c.from.x), S(c.from.y), S(c.from.z));
    const Vec3<S> at(S(c.at.x), S(c.at.y), S(c.at.z)), up(S(c.up.x), S(c.up.y), S(c.up.z));
    f.fwd = normalize(at - f.from);
    f.right = normalize(cross(f.fwd, up));
    f.up = normalize(cross(f.right, f.fwd));
    const double half_angle = double(c.angle_deg) * 3.14159265358979323846 / 360.0;
    f.spacing = S(2.0 * std::tan(half_angle) / double(c.height - 1));
    f.half_w = S(0.5 * double(c.width - 1));
    f.half_h = S(0.5 * double(c.height - 1));
    return f;
}

/// Radiance of the points (col, row) of image-plane coordinates, col = x0 + lane.
template <class Real, class S = num::Scalar<Real>>
void trace_row_span(TraceContext<S>& cx, const CameraFrame<S>& cam, S x0, S row, int count,
                    float* out /* 3 * count */) {
    constexpr int L = num::lanes<Real>;
    const Real ids = lane_ids<Real>();
    alignas(64) S r[L], gch[L], b[L];
    for (int base = 0; base < count; base += L) {
        const Real col = Real(S(x0 + S(base))) + ids;
        const num::Mask<Real> valid = ids < Real(S(count - base));
        const Real sx = (col - Real(cam.half_w)) * Real(cam.spacing);
        const Real sy = Real(S((cam.half_h - row) * cam.spacing));
        const Vec3<Real> dir = normalize(Vec3<Real>(cam.fwd) + Vec3<Real>(cam.right) * sx +
                                         Vec3<Real>(cam.up) * sy);
        const Real pixel = Real(S((row + S(0.5)) * S(count))) + (col - Real(x0));
        const Vec3<Real> rad = trace(cx, Vec3<Real>(cam.from), dir, valid, pixel);
        num::store(rad.x, r), num::store(rad.y, gch), num::store(rad.z, b);
        for (int k = 0; k < L && base + k < count; ++k) {
            out[3 * (base + k)] = float(r[k]);
            out[3 * (base + k) + 1] = float(gch[k]);
            out[3 * (base + k) + 2] = float(b[k]);
        }
    }
}

/// Tile shape of a packet of eye rays: as square as the lane count allows (16 lanes: 4 x 4),
/// so that the rays of a packet stay close together after reflection and refraction.
template <class Real>
constexpr int tile_width() {
    int w = 1;
    while (w * w < num::lanes<Real>) w *= 2;
    return w;
}

/// Radiance of the pixels of rows [y0, y1) in tiles of tile_width x (lanes / tile_width);
/// lanes past the image's right edge or row y1 are masked off.
template <class Real, class S = num::Scalar<Real>>
void trace_tiles(TraceContext<S>& cx, const CameraFrame<S>& cam, uint32_t W, uint32_t y0,
                 uint32_t y1, float* rgb /* rows y0.. */) {
    constexpr int L = num::lanes<Real>, TW = tile_width<Real>(), TH = L / TW;
    alignas(64) S dx[L], dy[L], r[L], gch[L], b[L];
    for (int k = 0; k < L; ++k) dx[k] = S(k % TW), dy[k] = S(k / TW);
    const Real lane_x = num::load<Real>(dx), lane_y = num::load<Real>(dy);
    for (uint32_t ty = y0; ty < y1; ty += uint32_t(TH))
        for (uint32_t tx = 0; tx < W; tx += uint32_t(TW)) {
            const Real col = Real(S(tx)) + lane_x, row = Real(S(ty)) + lane_y;
            const num::Mask<Real> valid = (col < Real(S(W))) & (row < Real(S(y1)));
            const Real sx = (col - Real(cam.half_w)) * Real(cam.spacing);
            const Real sy = (Real(cam.half_h) - row) * Real(cam.spacing);
            const Vec3<Real> dir = normalize(Vec3<Real>(cam.fwd) + Vec3<Real>(cam.right) * sx +
                                             Vec3<Real>(cam.up) * sy);
            const Vec3<Real> rad =
                trace(cx, Vec3<Real>(cam.from), dir, valid, row * Real(S(W)) + col);
            num::store(rad.x, r), num::store(rad.y, gch), num::store(rad.z, b);
            for (int k = 0; k < L; ++k) {
                const uint32_t x = tx + uint32_t(k % TW), y = ty + uint32_t(k / TW);
                if (x >= W || y >= y1) continue;
                float* out = rgb + (size_t(y - y0) * W + x) * 3;
                out[0] = float(r[k]), out[1] = float(gch[k]), out[2] = float(b[k]);
            }
        }
}

template <class Real, class S = num::Scalar<Real>>
void render_rows_impl(const SceneDesc& sc, const GridData<S>& g, const LightMeshData<S>* mesh,
                      const RenderParams& params, uint32_t row_begin, uint32_t row_end,
                      float* rgb, float* scratch, RayStats& stats) {
    const CameraFrame<S> cam = camera_frame<S>(sc.camera);
    const uint32_t W = sc.camera.width, H = sc.camera.height;
    TraceContext<S> cx{sc, g, params.method == Method::lmm ? mesh : nullptr, params, stats, {}, {}};
    if (!params.spd_corners) {
        trace_tiles<Real>(cx, cam, W, row_begin, row_end, rgb);
    } else {
        // Corner rows y - 1/2 for y = row_begin .. row_end; ray counts of corner row y go to
        // the range that holds pixel row y (the last range also takes corner row H).
        float* rows[2] = {scratch, scratch + size_t(W + 1) * 3};
        for (uint32_t cy = row_begin; cy <= row_end; ++cy) {
            RayStats uncredited;
            TraceContext<S> quiet{sc, g, cx.mesh, params, uncredited, {}, {}};
            const bool credit = cy < row_end || row_end == H;
            TraceContext<S>& use = credit ? cx : quiet;
            trace_row_span<Real>(use, cam, S(-0.5), S(S(cy) - S(0.5)), int(W + 1),
                                 rows[cy & 1]);
            if (cy == row_begin) continue;
            const float* a = rows[(cy - 1) & 1];
            const float* b = rows[cy & 1];
            float* out = rgb + size_t(cy - 1 - row_begin) * W * 3;
            for (uint32_t x = 0; x < W; ++x)
                for (int c = 0; c < 3; ++c)
                    out[3 * x + c] = 0.25f * (a[3 * x + c] + a[3 * (x + 1) + c] +
                                              b[3 * x + c] + b[3 * (x + 1) + c]);
        }
    }
    stats.lmm_points += cx.lmm.points;
    stats.lmm_fallbacks += cx.lmm.fallbacks;
    stats.lmm_full_points += cx.lmm.full_points;
    stats.lmm_certified_points += cx.lmm.certified;
    stats.lmm_nodes += cx.lmm.nodes;
    stats.node_tests += cx.lmm.node_tests;
}

}  // namespace lmm::detail
