// Rendering a stability case with both methods on one path, and holding the library's
// pictures to the oracle (stability_oracle.h) pixel by pixel. No gtest here: lmm-stability
// uses it too (stability_support.h adds the test wrappers).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>
#include <string>

#include "image_io.h"
#include "render_job.h"
#include "stability_scenes.h"

namespace lmm::stability {

struct Rendered {
    host::Prepared rrta_prep, lmm_prep;
    host::Frame rrta, lmm;
};

/// RRTA and LMM of one scene on one path (two threads); false and *error on failure.
inline bool render_pair(const SceneDesc& sc, Path path, float h, float ki, Rendered* out,
                        std::string* error, double ambient = 0.05) {
    for (Method m : {Method::rrta, Method::lmm}) {
        host::JobOptions o;
        o.method = m, o.path = path, o.h = h, o.ki = ki, o.ambient = float(ambient);
        o.threads = 2;
        std::string err;
        host::Prepared& p = m == Method::rrta ? out->rrta_prep : out->lmm_prep;
        host::Frame& f = m == Method::rrta ? out->rrta : out->lmm;
        if (!host::run(sc, o, &p, &f, &err)) {
            *error = (m == Method::rrta ? "rrta: " : "lmm: ") + err;
            return false;
        }
    }
    return true;
}

/// What the comparison with the oracle found on one path.
struct OracleCheck {
    size_t pixels = 0, decided = 0, lmm_points_decided = 0, lmm_points_undecided = 0;
    size_t fallbacks_decided = 0;       // decided pixels with m = 0
    size_t hit_undecided = 0;           // undecided pixels whose eye ray hit a surface
    size_t inside_decided = 0;          // decided pixels with candidate nodes inside a solid
    size_t penumbra_decided = 0;        // decided pixels where the oracle's LMM is strictly
                                        // between its unlit and lit values (soft shadow)
    size_t rrta_off = 0, lmm_off = 0;   // decided pixels off by more than the tolerance
    size_t fallback_not_rrta = 0;       // decided m = 0 pixels whose LMM differs from RRTA
    double worst_rrta = 0, worst_lmm = 0;
    std::string first_lmm_off;
    size_t why[10] = {};               // undecided pixels by reason (Pixel::why)          // description of the first offending pixel
};

/// Radiance tolerance: float rounding of A Kd c + sum I Kd c (n.l) vbar (a few ulps of values
/// below 2) plus the float hit point's effect on n.l (relative 1e-6 of the coordinates over a
/// light distance of at least 1): about 2e-6; 1e-5 leaves a factor 5. A single node more or
/// less in D(P) changes vbar by at least 1 / (255 m) of Kd c (n.l) I, far above it except at
/// n.l < 1e-3, which only grazing light reaches.
constexpr double radiance_tol = 1e-5;

/// Geometric tolerance of the oracle: 2e-5 of the scene's extent (the larger of the bounding
/// box diagonal and the largest coordinate, as the library measures it), above the library's
/// spawn offset (128 float epsilons = 1.5e-5 of the extent) and far above float rounding of
/// the coordinates (1e-7 of the extent per operation).
inline double oracle_tol(const Grid& g) {
    const oracle::V3 lo = oracle::v3(g.bounds_min), hi = oracle::v3(g.bounds_max);
    double mag = oracle::len(hi - lo);
    for (int k = 0; k < 3; ++k) mag = std::max({mag, std::fabs(lo[k]), std::fabs(hi[k])});
    return 2e-5 * mag;
}

inline OracleCheck check_against_oracle(const Scene& s, const Rendered& r, double ambient,
                                        double tol) {
    const oracle::Lattice L = oracle::lattice_of(r.lmm_prep.grid, r.lmm_prep.mesh);
    const std::vector<oracle::Pixel> px = oracle::evaluate(s, L, ambient, tol);
    OracleCheck c;
    c.pixels = px.size();
    for (size_t i = 0; i < px.size(); ++i) {
        const oracle::Pixel& p = px[i];
        if (!p.decided) {
            ++c.why[p.why];
            c.lmm_points_undecided += p.lmm_points;
            c.hit_undecided += p.hit;
            continue;
        }
        ++c.decided;
        c.lmm_points_decided += p.lmm_points;
        c.fallbacks_decided += p.fallback;
        c.inside_decided += p.inside_candidates > 0;
        c.penumbra_decided += p.lmm[0] > p.unlit[0] + 1e-4f && p.lmm[0] < p.lit[0] - 1e-4f;
        bool rrta_bad = false, lmm_bad = false, fb_bad = false;
        for (int k = 0; k < 3; ++k) {
            const double er = std::fabs(double(r.rrta.rgb[3 * i + k]) - double(p.rrta[k]));
            const double el = std::fabs(double(r.lmm.rgb[3 * i + k]) - double(p.lmm[k]));
            c.worst_rrta = std::max(c.worst_rrta, er);
            c.worst_lmm = std::max(c.worst_lmm, el);
            if (!(er <= radiance_tol)) rrta_bad = true;
            if (!(el <= radiance_tol)) lmm_bad = true;
            if (p.fallback && r.lmm.rgb[3 * i + k] != r.rrta.rgb[3 * i + k]) fb_bad = true;
        }
        if (lmm_bad) {
            if (c.first_lmm_off.empty()) {
                char b[300];
                std::snprintf(b, sizeof b,
                              "pixel (%zu, %zu) P = (%.4f %.4f %.4f) m = %d: lmm %.6f oracle "
                              "%.6f (rrta %.6f, unlit %.6f, lit %.6f)",
                              i % s.camera.width, i / s.camera.width, p.P.x, p.P.y, p.P.z, p.m,
                              double(r.lmm.rgb[3 * i]), double(p.lmm[0]), double(p.rrta[0]),
                              double(p.unlit[0]), double(p.lit[0]));
                c.first_lmm_off = b;
            }
            ++c.lmm_off;
        }
        c.rrta_off += rrta_bad;
        c.fallback_not_rrta += fb_bad;
    }
    return c;
}

/// Pixels of `img` outside the 3x3-neighbourhood range (+-1 code) of `ref`, in 8-bit sRGB: a
/// sub-pixel shift of edges stays inside it, a speckle (acne, a hole, a lost shadow) does not.
/// Pixels whose `skip` byte is set are not counted.
inline size_t outside_neighbourhood(const std::vector<float>& img, const std::vector<float>& ref,
                                    int w, int h, const std::vector<char>* skip = nullptr) {
    size_t n = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            if (skip && (*skip)[size_t(y) * size_t(w) + size_t(x)]) continue;
            bool bad = false;
            for (int k = 0; k < 3; ++k) {
                int lo = 255, hi = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int xx = std::clamp(x + dx, 0, w - 1), yy = std::clamp(y + dy, 0, h - 1);
                        const int c = img::linear_to_srgb8(ref[(size_t(yy) * size_t(w) + size_t(xx)) * 3 + size_t(k)]);
                        lo = std::min(lo, c), hi = std::max(hi, c);
                    }
                const int c = img::linear_to_srgb8(img[(size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(k)]);
                bad |= c < lo - 1 || c > hi + 1;
            }
            n += bad;
        }
    return n;
}

}  // namespace lmm::stability
