// An independent per-pixel oracle of SPEC sections 2-3 for simple analytic scenes (spheres and
// axis-aligned boxes, a box of zero thickness on one axis being a rectangle), shared by the
// stability tests and the lmm-stability report. It computes, in double and by brute force over
// every primitive, what RRTA and the light meshes method must give at each pixel: the hit point,
// the shadow rays, and D(P) over the lattice nodes (SPEC section 3, steps 1-4, with the node
// bytes q = floor(255 v + 0.5)). It knows nothing of the library's grid or shortcuts.
//
// Rounding: the library works in float (simd path) and offsets ray origins; a pixel whose answer
// could depend on that (a node within `tol` of the sphere B(P, r), of the front plane or of the
// eps shell, a segment passing within `tol` of a primitive's edge or silhouette, a hit at either
// end of a segment, n.l near 0) is marked undecided and not compared. Only pixels whose eye ray
// meets an opaque, purely diffuse surface (Ks = 0, T = 0) are decided: elsewhere the Whitted tree
// has children the oracle does not follow.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "lmm/render.h"

namespace lmm::oracle {

struct V3 {
    double x = 0, y = 0, z = 0;
    double operator[](int k) const { return k == 0 ? x : (k == 1 ? y : z); }
    double& operator[](int k) { return k == 0 ? x : (k == 1 ? y : z); }
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double len(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 unit(V3 a) { return a * (1.0 / len(a)); }
inline V3 v3(Float3 f) { return {f.x, f.y, f.z}; }
inline Float3 f3(V3 v) { return {float(v.x), float(v.y), float(v.z)}; }

struct Mat {
    V3 colour{1, 1, 1};
    double kd = 0.8, ks = 0, t = 0, ior = 1;
};

/// An analytic scene: spheres and axis-aligned boxes; a box whose extent is 0 on exactly one
/// axis is a rectangle (given to the library as a 4-vertex polygon).
struct Scene {
    struct Ball {
        V3 c;
        double r;
        uint32_t mat;
    };
    struct Block {
        V3 lo, hi;
        uint32_t mat;
    };
    std::vector<Ball> balls;
    std::vector<Block> blocks;
    std::vector<Mat> mats;
    std::vector<PointLight> lights;
    Camera camera{{0, 3, 8}, {0, 0, 0}, {0, 1, 0}, 45.0f, 96, 72};
    V3 background{0, 0, 0};

    uint32_t mat(double kd, V3 colour = {1, 1, 1}, double t = 0, double ior = 1, double ks = 0) {
        Mat m;
        m.kd = kd, m.colour = colour, m.t = t, m.ior = ior, m.ks = ks;
        mats.push_back(m);
        return uint32_t(mats.size() - 1);
    }
    void ball(V3 c, double r, uint32_t m) { balls.push_back({c, r, m}); }
    void block(V3 lo, V3 hi, uint32_t m) { blocks.push_back({lo, hi, m}); }
    void light(V3 p, V3 i = {1, 1, 1}) { lights.push_back({f3(p), f3(i)}); }

    /// Library view of the scene. The arrays live in this object; desc() is valid until the
    /// scene changes. Spheres come first, then boxes, then rectangles (SceneDesc order).
    SceneDesc desc() {
        spheres_.clear(), boxes_.clear(), polys_.clear(), verts_.clear(), materials_.clear();
        for (const Mat& m : mats)
            materials_.push_back({f3(m.colour), float(m.kd), float(m.ks), 10.0f, float(m.t),
                                  float(m.ior)});
        for (const Ball& b : balls) spheres_.push_back({f3(b.c), float(b.r), b.mat});
        for (const Block& b : blocks) {
            int flat = -1;
            for (int k = 0; k < 3; ++k)
                if (b.hi[k] == b.lo[k]) flat = k;
            if (flat < 0) {
                boxes_.push_back({f3(b.lo), f3(b.hi), b.mat});
                continue;
            }
            const int u = (flat + 1) % 3, v = (flat + 2) % 3;
            polys_.push_back({uint32_t(verts_.size()), 4, b.mat});
            const double us[4] = {b.lo[u], b.hi[u], b.hi[u], b.lo[u]};
            const double vs[4] = {b.lo[v], b.lo[v], b.hi[v], b.hi[v]};
            for (int k = 0; k < 4; ++k) {
                V3 p = b.lo;
                p[u] = us[k], p[v] = vs[k];
                verts_.push_back(f3(p));
            }
        }
        SceneDesc d;
        d.spheres = spheres_.data(), d.sphere_count = uint32_t(spheres_.size());
        d.boxes = boxes_.data(), d.box_count = uint32_t(boxes_.size());
        d.polygons = polys_.data(), d.polygon_count = uint32_t(polys_.size());
        d.polygon_vertices = verts_.data(), d.polygon_vertex_count = uint32_t(verts_.size());
        d.materials = materials_.data(), d.material_count = uint32_t(materials_.size());
        d.lights = lights.data(), d.light_count = uint32_t(lights.size());
        d.camera = camera;
        d.background = f3(background);
        return d;
    }

private:
    std::vector<Sphere> spheres_;
    std::vector<Box> boxes_;
    std::vector<Polygon> polys_;
    std::vector<Float3> verts_;
    std::vector<Material> materials_;
};

/// Scaled and moved copy (x -> s x + shift) of every position, radius, the camera and lights.
inline Scene transformed(const Scene& in, double s, V3 shift) {
    Scene o = in;
    auto map = [&](V3 p) { return p * s + shift; };
    for (auto& b : o.balls) b.c = map(b.c), b.r *= s;
    for (auto& b : o.blocks) b.lo = map(b.lo), b.hi = map(b.hi);
    for (auto& l : o.lights) l.position = f3(map(v3(l.position)));
    o.camera.from = f3(map(v3(in.camera.from)));
    o.camera.at = f3(map(v3(in.camera.at)));
    return o;
}

/// One crossing of a line with a primitive surface: distance, primitive, outward normal, and
/// whether the crossing is too close to an edge or silhouette to be sure of (within tol).
struct Crossing {
    double t;
    int prim;  // balls first, then blocks
    V3 n;
    bool fragile;
};

/// Every crossing of the line o + t d (unit d) with every primitive, t in (tmin, tmax).
inline void crossings(const Scene& s, V3 o, V3 d, double tmin, double tmax, double tol,
                      std::vector<Crossing>* out) {
    out->clear();
    for (size_t i = 0; i < s.balls.size(); ++i) {
        const auto& b = s.balls[i];
        const V3 oc = o - b.c;
        const double bb = dot(oc, d);
        const V3 perp = oc - d * bb;
        const double disc = b.r * b.r - dot(perp, perp);
        if (disc < 0 && len(perp) > b.r + tol) continue;
        const bool fragile = std::fabs(len(perp) - b.r) <= tol;
        const double sq = std::sqrt(std::max(disc, 0.0));
        for (double t : {-bb - sq, -bb + sq})
            if (t > tmin && t < tmax) out->push_back({t, int(i), unit(o + d * t - b.c), fragile});
    }
    for (size_t i = 0; i < s.blocks.size(); ++i) {
        const auto& b = s.blocks[i];
        // Each of the six faces (a rectangle has two coincident ones; keep one).
        for (int a = 0; a < 3; ++a) {
            const bool flat = b.lo[a] == b.hi[a];
            for (int side = 0; side < (flat ? 1 : 2); ++side) {
                if (d[a] == 0) continue;
                const double plane = side ? b.hi[a] : b.lo[a];
                const double t = (plane - o[a]) / d[a];
                if (!(t > tmin && t < tmax)) continue;
                const V3 p = o + d * t;
                bool inside = true, fragile = false;
                for (int k = 0; k < 3; ++k) {
                    if (k == a) continue;
                    if (p[k] < b.lo[k] - tol || p[k] > b.hi[k] + tol) inside = false;
                    if (std::fabs(p[k] - b.lo[k]) <= tol || std::fabs(p[k] - b.hi[k]) <= tol)
                        fragile = true;
                }
                if (!inside) continue;
                const bool really = [&] {
                    for (int k = 0; k < 3; ++k)
                        if (k != a && (p[k] < b.lo[k] || p[k] > b.hi[k])) return false;
                    return true;
                }();
                if (!really && !fragile) continue;
                V3 n;
                n[a] = side ? 1 : -1;
                out->push_back({t, int(s.balls.size() + i), n, fragile || !really});
            }
        }
    }
    std::sort(out->begin(), out->end(),
              [](const Crossing& x, const Crossing& y) { return x.t < y.t; });
}

inline const Mat& mat_of(const Scene& s, int prim) {
    const int nb = int(s.balls.size());
    return s.mats[prim < nb ? s.balls[size_t(prim)].mat : s.blocks[size_t(prim - nb)].mat];
}

/// Distance from x to the nearest primitive surface.
inline double surface_distance(const Scene& s, V3 x) {
    double best = HUGE_VAL;
    for (const auto& b : s.balls) best = std::min(best, std::fabs(len(x - b.c) - b.r));
    for (const auto& b : s.blocks) {
        double out2 = 0, inside = HUGE_VAL;
        bool in = true;
        for (int k = 0; k < 3; ++k) {
            const double e = std::max({b.lo[k] - x[k], x[k] - b.hi[k], 0.0});
            out2 += e * e;
            if (x[k] <= b.lo[k] || x[k] >= b.hi[k]) in = false;
            inside = std::min({inside, x[k] - b.lo[k], b.hi[k] - x[k]});
        }
        best = std::min(best, in ? inside : std::sqrt(out2));
    }
    return best;
}

/// Transmittance of the segment a -> b per SPEC section 2 (product of T over crossings, 0 at
/// an opaque one); *fragile when a crossing is near an edge, a silhouette or an end.
/// Crossings of primitive `own` (the surface a starts on) within tol of a are not counted.
inline double transmittance(const Scene& s, V3 a, V3 b, double tol, bool* fragile, int own = -1) {
    const V3 ab = b - a;
    const double l = len(ab);
    if (l == 0) return 1;
    const V3 d = ab * (1.0 / l);
    std::vector<Crossing> cs;
    crossings(s, a, d, -tol, l + tol, tol, &cs);
    double v = 1;
    // An opaque crossing well inside the segment settles it, whatever happens at its ends.
    bool doubtful = false;
    for (const Crossing& c : cs) {
        if (c.prim == own && std::fabs(c.t) < tol) continue;
        const bool sure = !c.fragile && c.t >= tol && c.t <= l - tol;
        if (sure && mat_of(s, c.prim).t == 0) return 0;
        if (!sure) doubtful = true;
        if (c.t <= 0 || c.t >= l) continue;
        v *= mat_of(s, c.prim).t;
    }
    if (doubtful) *fragile = true;
    return v;
}

struct Pixel {
    bool decided = false;   // the oracle is sure of both values
    int why = 0;            // first reason it is not: 1 edge, 2 material, 3 n.l, 4 shadow ray,
                            // 5 node at r, 6 front, 7 eps shell, 8 node segment, 9 node byte
    bool hit = false;       // eye ray met a surface
    bool lmm_points = false;  // D(P) formed (some light with n.l > 0)
    bool fallback = false;  // m = 0
    int m = 0;
    int inside_candidates = 0;  // stored nodes within r and in front of P that lie inside a
                                // closed solid (sphere or box): step 3 must drop every one
    float rrta[3] = {0, 0, 0}, lmm[3] = {0, 0, 0};
    float unlit[3] = {0, 0, 0}, lit[3] = {0, 0, 0};  // V = 0 and V = 1 for every light
    V3 P, n;
};

inline void undecide(Pixel& p, int why) {
    if (p.decided) p.why = why;
    p.decided = false;
}

struct Lattice {
    V3 origin;
    double h, r, eps;
    int dims[3];
};

/// The lattice of SPEC section 3 as the library laid it out: o = bounding box minimum - r.
inline Lattice lattice_of(const Grid& g, const LightMesh& mesh) {
    Lattice L;
    L.h = double(mesh.h), L.r = double(mesh.r), L.eps = double(mesh.eps);
    L.origin = v3(g.bounds_min) - V3{L.r, L.r, L.r};
    for (int k = 0; k < 3; ++k) L.dims[k] = int(mesh.dims[k]);
    return L;
}

/// Both methods at every pixel. `tol` is the distance below which the oracle does not trust a
/// geometric decision (scene units; above the library's spawn offset); decisions against eps
/// (the front plane and the eps shell, where nodes on a face lie at distance 0) use eps / 4.
/// Without `with_lmm`, D(P) is not formed (Pixel::lmm is RRTA's value).
inline std::vector<Pixel> evaluate(const Scene& s, const Lattice& L, double ambient, double tol,
                                   bool with_lmm = true) {
    const double tol_eps = 0.25 * L.eps;
    const Camera& c = s.camera;
    const V3 from = v3(c.from), fwd = unit(v3(c.at) - from);
    const V3 right = unit(cross(fwd, v3(c.up))), up = unit(cross(right, fwd));
    const double spacing = 2.0 * std::tan(double(c.angle_deg) * M_PI / 360.0) / (c.height - 1);
    std::vector<Pixel> px(size_t(c.width) * c.height);
    std::vector<Crossing> cs;
    for (uint32_t y = 0; y < c.height; ++y)
        for (uint32_t x = 0; x < c.width; ++x) {
            Pixel& p = px[size_t(y) * c.width + x];
            const V3 d = unit(fwd + right * ((x - 0.5 * (c.width - 1)) * spacing) +
                              up * ((0.5 * (c.height - 1) - y) * spacing));
            crossings(s, from, d, 0, HUGE_VAL, tol, &cs);
            p.decided = true;
            if (cs.empty()) {
                for (int k = 0; k < 3; ++k)
                    p.rrta[k] = p.lmm[k] = p.unlit[k] = p.lit[k] = float(s.background[k]);
                continue;
            }
            const Crossing& h = cs[0];
            const int own = h.prim;
            if (h.fragile || (cs.size() > 1 && cs[1].prim != h.prim && cs[1].t - h.t <= tol))
                undecide(p, 1);
            const Mat& m = mat_of(s, h.prim);
            if (m.ks > 0 || m.t > 0) undecide(p, 2);
            p.hit = true;
            p.P = from + d * h.t;
            p.n = dot(h.n, d) > 0 ? h.n * -1.0 : h.n;
            double base[3], lit[3] = {0, 0, 0}, rr[3] = {0, 0, 0};
            for (int k = 0; k < 3; ++k) base[k] = ambient * m.kd * m.colour[k];
            std::vector<double> ndl(s.lights.size());
            for (size_t i = 0; i < s.lights.size(); ++i) {
                const V3 lp = v3(s.lights[i].position);
                ndl[i] = dot(p.n, unit(lp - p.P));
                if (std::fabs(ndl[i]) <= 1e-6) undecide(p, 3);
                if (ndl[i] <= 0) continue;
                p.lmm_points = true;
                bool fr = false;
                const double v = transmittance(s, p.P + p.n * (0.01 * tol), lp, tol, &fr, own);
                if (fr) undecide(p, 4);
                for (int k = 0; k < 3; ++k) {
                    const double w = v3(s.lights[i].intensity)[k] * m.kd * m.colour[k] * ndl[i];
                    lit[k] += w, rr[k] += v * w;
                }
            }
            for (int k = 0; k < 3; ++k) {
                p.unlit[k] = float(base[k]), p.lit[k] = float(base[k] + lit[k]);
                p.rrta[k] = p.lmm[k] = float(base[k] + rr[k]);
            }
            if (!p.lmm_points || !with_lmm) continue;
            // D(P): nodes within r, in front by more than eps, stored (not within eps of a
            // surface), visible from P; mean of their bytes per light.
            std::vector<double> sum(s.lights.size(), 0.0);
            int lo[3], hi[3];
            for (int k = 0; k < 3; ++k) {
                lo[k] = int(std::floor((p.P[k] - L.r - L.origin[k]) / L.h));
                hi[k] = int(std::ceil((p.P[k] + L.r - L.origin[k]) / L.h));
                lo[k] = std::max(lo[k], 0);
                hi[k] = std::min(hi[k], L.dims[k] - 1);
            }
            for (int k = lo[2]; k <= hi[2]; ++k)
                for (int j = lo[1]; j <= hi[1]; ++j)
                    for (int i = lo[0]; i <= hi[0]; ++i) {
                        const V3 xn = L.origin + V3{L.h * i, L.h * j, L.h * k};
                        const double dist = len(xn - p.P);
                        if (std::fabs(dist - L.r) <= tol) undecide(p, 5);
                        if (dist > L.r) continue;
                        const double front = dot(xn - p.P, p.n);
                        if (std::fabs(front - L.eps) <= tol_eps) undecide(p, 6);
                        if (front <= L.eps) continue;
                        const double sd = surface_distance(s, xn);
                        if (std::fabs(sd - L.eps) <= tol_eps) undecide(p, 7);
                        if (sd <= L.eps) continue;
                        for (const auto& b : s.balls) p.inside_candidates += len(xn - b.c) < b.r;
                        for (const auto& b : s.blocks) {
                            bool in = true;
                            for (int a = 0; a < 3; ++a) in &= xn[a] > b.lo[a] && xn[a] < b.hi[a];
                            p.inside_candidates += in;
                        }
                        bool fr = false;
                        // Visible: no surface crossed (any T) between P and the node.
                        const V3 o = p.P + p.n * (0.01 * tol);
                        const V3 od = xn - o;
                        crossings(s, o, unit(od), -tol, len(od) + tol, tol, &cs);
                        bool blocked = false, sure_block = false;
                        for (const Crossing& q : cs) {
                            if (q.prim == own && std::fabs(q.t) < tol) continue;
                            const bool sure = !q.fragile && q.t >= tol && q.t <= len(od) - tol;
                            if (!sure) fr = true;
                            sure_block |= sure;
                            blocked |= q.t > 0 && q.t < len(od);
                        }
                        if (fr && !sure_block) undecide(p, 8);
                        if (blocked) continue;
                        ++p.m;
                        for (size_t li = 0; li < s.lights.size(); ++li) {
                            bool f2 = false;
                            const double v =
                                transmittance(s, xn, v3(s.lights[li].position), tol, &f2);
                            const double q255 = std::floor(255.0 * v + 0.5);
                            // A byte on a rounding tie of the transmittance is fragile too.
                            if (f2 || std::fabs(255.0 * v + 0.5 - q255) < 1e-4) undecide(p, 9);
                            sum[li] += q255;
                        }
                    }
            if (p.m == 0) {
                p.fallback = true;
                continue;
            }
            double lm[3] = {base[0], base[1], base[2]};
            for (size_t i = 0; i < s.lights.size(); ++i) {
                if (ndl[i] <= 0) continue;
                const double vbar = sum[i] / (255.0 * p.m);
                for (int k = 0; k < 3; ++k)
                    lm[k] += vbar * v3(s.lights[i].intensity)[k] * m.kd * m.colour[k] * ndl[i];
            }
            for (int k = 0; k < 3; ++k) p.lmm[k] = float(lm[k]);
        }
    return px;
}

}  // namespace lmm::oracle
