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
        const Vec3<Real> rad = trace(cx, Vec3<Real>(cam.from), dir, valid);
        num::store(rad.x, r), num::store(rad.y, gch), num::store(rad.z, b);
        for (int k = 0; k < L && base + k < count; ++k) {
            out[3 * (base + k)] = float(r[k]);
            out[3 * (base + k) + 1] = float(gch[k]);
            out[3 * (base + k) + 2] = float(b[k]);
        }
    }
}

template <class Real, class S = num::Scalar<Real>>
void render_rows_impl(const SceneDesc& sc, const GridData<S>& g, const LightMeshData<S>* mesh,
                      const RenderParams& params, uint32_t row_begin, uint32_t row_end,
                      float* rgb, float* scratch, RayStats& stats) {
    const CameraFrame<S> cam = camera_frame<S>(sc.camera);
    const uint32_t W = sc.camera.width, H = sc.camera.height;
    TraceContext<S> cx{sc, g, params.method == Method::lmm ? mesh : nullptr, params, stats, {}};
    if (!params.spd_corners) {
        for (uint32_t y = row_begin; y < row_end; ++y)
            trace_row_span<Real>(cx, cam, S(0), S(y), int(W),
                                 rgb + size_t(y - row_begin) * W * 3);
    } else {
        // Corner rows y - 1/2 for y = row_begin .. row_end; ray counts of corner row y go to
        // the range that holds pixel row y (the last range also takes corner row H).
        float* rows[2] = {scratch, scratch + size_t(W + 1) * 3};
        for (uint32_t cy = row_begin; cy <= row_end; ++cy) {
            RayStats uncredited;
            TraceContext<S> quiet{sc, g, cx.mesh, params, uncredited, {}};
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
    stats.lmm_nodes += cx.lmm.nodes;
    stats.node_tests += cx.lmm.node_tests;
}

}  // namespace lmm::detail
