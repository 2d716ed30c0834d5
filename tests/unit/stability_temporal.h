// Temporal stability: the camera, or separately the light, moves in small steps; the flicker of
// a frame pair is the mean absolute change of the shadow factor s = (U - U_unlit) / (U_lit -
// U_unlit) (1 lit, 0 in shadow; U_lit and U_unlit from the oracle for V = 1 and V = 0) over the
// pixels in shadow or penumbra (s < 0.999 in either frame, by either method: one mask for both
// methods). Shared by the stability test and the lmm-stability report.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "render_job.h"
#include "stability_scenes.h"

namespace lmm::stability {

struct FlickerSeries {
    std::vector<double> rrta, lmm;  // per frame pair k -> k+1
    std::vector<size_t> mask;       // pixels in the mask per pair
    std::vector<std::vector<float>> rrta_frames, lmm_frames;  // kept when asked
    std::string error;
};

/// Camera orbit step (degrees about the y axis through `at`) or light step (scene units along
/// x) of frame k.
inline Scene moved(const Scene& base, bool camera, int k, double step) {
    Scene s = base;
    if (camera) {
        const double a = k * step * M_PI / 180;
        const oracle::V3 at = oracle::v3(base.camera.at), d = oracle::v3(base.camera.from) - at;
        const oracle::V3 r{d.x * std::cos(a) - d.z * std::sin(a), d.y,
                           d.x * std::sin(a) + d.z * std::cos(a)};
        s.camera.from = oracle::f3(at + r);
    } else {
        s.lights[0].position.x = float(double(base.lights[0].position.x) + k * step);
    }
    return s;
}

inline FlickerSeries flicker(const Scene& base, bool camera, int frames, double step, Path path,
                             bool keep_frames = false, double ambient = 0.05) {
    FlickerSeries out;
    std::vector<std::vector<double>> s_prev(2);
    std::vector<char> weight_prev;
    host::Prepared keep_rrta, keep_lmm;  // a moving camera reuses grid and light mesh
    for (int k = 0; k < frames; ++k) {
        Scene sk = moved(base, camera, k, step);
        const SceneDesc sc = sk.desc();
        host::Frame f[2];
        for (int m = 0; m < 2; ++m) {
            host::JobOptions o;
            o.method = m ? Method::lmm : Method::rrta, o.path = path, o.ambient = float(ambient);
            o.h = default_h, o.ki = default_ki, o.threads = 2;
            host::Prepared& p = m ? keep_lmm : keep_rrta;
            if ((k == 0 || !camera) && !host::prepare(sc, o, &p, &out.error)) return out;
            if (!host::render(sc, p, o, &f[m], &out.error)) return out;
        }
        const oracle::Lattice L = oracle::lattice_of(keep_lmm.grid, keep_lmm.mesh);
        const auto px = oracle::evaluate(sk, L, ambient, 1e-4, false);
        std::vector<std::vector<double>> s_now(2, std::vector<double>(px.size(), 1.0));
        std::vector<char> weight(px.size(), 0);
        for (size_t i = 0; i < px.size(); ++i) {
            const double span = double(px[i].lit[1]) - double(px[i].unlit[1]);
            if (!px[i].hit || span < 0.02) continue;  // unlit by geometry, or background
            weight[i] = 1;
            for (int m = 0; m < 2; ++m)
                s_now[m][i] = (double(f[m].rgb[3 * i + 1]) - double(px[i].unlit[1])) / span;
        }
        if (k > 0) {
            double sum[2] = {0, 0};
            size_t n = 0;
            for (size_t i = 0; i < px.size(); ++i) {
                if (!weight[i] || !weight_prev[i]) continue;
                bool in = false;
                for (int m = 0; m < 2; ++m)
                    in |= s_now[m][i] < 0.999 || s_prev[m][i] < 0.999;
                if (!in) continue;
                ++n;
                for (int m = 0; m < 2; ++m) sum[m] += std::fabs(s_now[m][i] - s_prev[m][i]);
            }
            out.rrta.push_back(n ? sum[0] / double(n) : 0);
            out.lmm.push_back(n ? sum[1] / double(n) : 0);
            out.mask.push_back(n);
        }
        s_prev = std::move(s_now);
        weight_prev = std::move(weight);
        if (keep_frames) {
            out.rrta_frames.push_back(f[0].rgb);
            out.lmm_frames.push_back(f[1].rgb);
        }
    }
    return out;
}

}  // namespace lmm::stability
