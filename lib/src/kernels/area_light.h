// Area-light sampling: the ground truth of soft shadows that LMM imitates (render.h,
// RenderParams::light_radius / light_samples). Each point light becomes a sphere of radius R
// around its position; V_R(i,P) is the share of N sample directions, spread evenly over the
// cone the sphere subtends from P, whose shadow segment P -> sphere reaches it, each weighted
// by the product of T over its crossings (the V of SPEC section 2). Omega(i,P) stays the point
// light's (centre direction), so only V changes and LMM's vbar compares with V_R directly.
//
// The sample set is deterministic: a golden-ratio lattice over the cone, uniform in solid
// angle (sample k: u = (k + 1/2) / N along cos(theta), phi = 2 pi frac(k / golden ratio)),
// shifted per point by a hash of (pixel, light, ray depth). The shift turns the banding of one
// fixed set into noise; a fixed hash makes every run, and both paths, use the same directions.
#pragma once
#include <cmath>

#include "kernels/grid_traverse.h"
#include "lmm/render.h"

namespace lmm::detail {

/// Integer mix of 32 bits (the xor-shift-multiply structure of Wellons' "lowbias32" hash).
inline uint32_t area_light_hash(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

/// Visibility V_R of light `centre` (radius R = params.light_radius, N = params.light_samples)
/// from the points P of the lanes `lanes` (shading normal ns, geometric normal ng, both turned
/// to the viewer). `pixel` numbers the image sample each lane belongs to. Samples below the
/// tangent plane (ns.w <= 0) count as blocked: the surface itself hides that part of the light.
/// Where P lies inside the sphere every sample takes the centre direction (a point light).
/// Adds the shadow rays it traces to *rays.
template <class Real, class S>
Real area_light_visibility(const GridData<S>& g, const RenderParams& params, const Vec3<S>& centre,
                           uint32_t light_index, int depth, const Vec3<Real>& P,
                           const Vec3<Real>& ng, const Vec3<Real>& ns, const Real& pixel,
                           const Real& offset, const num::Mask<Real>& lanes, uint64_t* rays) {
    using M = num::Mask<Real>;
    constexpr int L = num::lanes<Real>;
    const Real zero = num::constant<Real>(0.0), one = num::constant<Real>(1.0);
    const uint32_t n = params.light_samples;

    // Cone around the centre direction l: cos of its half-angle, sin^2 = R^2 / d^2.
    const Vec3<Real> to = Vec3<Real>(centre) - P;
    const Real d2 = dot(to, to), d = num::sqrt(d2);
    const Vec3<Real> l = to * (one / d);
    const Real R = Real(S(params.light_radius));
    const M outside = d > R;
    const Real r2 = num::select(outside, R * R, zero);
    const Real cos_max = num::sqrt(num::max(one - r2 / d2, zero));

    // Orthonormal frame (t1, t2, l), branch-free (Duff et al. 2017, "Building an orthonormal
    // basis, revisited").
    const Real sgn = num::select(l.z >= zero, one, -one);
    const Real a = -one / (sgn + l.z), b = l.x * l.y * a;
    const Vec3<Real> t1(one + sgn * l.x * l.x * a, sgn * b, -sgn * l.x);
    const Vec3<Real> t2(b, sgn + l.y * l.y * a, -l.y);

    // Per-lane shift of the lattice: u by `shift_u`, phi by the angle `rot` (as cos, sin).
    // The hash is integer work per lane; the sine and cosine run on the packet.
    alignas(64) S pix[L], su[L], sr[L];
    num::store(pixel, pix);
    const double two_pi = 6.283185307179586;
    const uint32_t salt = area_light_hash(light_index * 8u + uint32_t(depth));
    for (int k = 0; k < L; ++k) {
        const uint32_t h1 = area_light_hash(uint32_t(pix[k]) ^ salt);
        const uint32_t h2 = area_light_hash(h1 ^ 0x68e31da4u);
        su[k] = S(double(h1 >> 8) * 0x1p-24);  // exact in float and double
        sr[k] = S(double(h2 >> 8) * 0x1p-24);
    }
    const Real shift_u = num::load<Real>(su);
    Real rot_s, rot_c;
    num::sin_cos(num::load<Real>(sr) * Real(S(two_pi)), &rot_s, &rot_c);

    // phi_k by rotation with the golden angle, in double whatever the path, so that both paths
    // take the same lattice.
    const double golden = 2.0 / (1.0 + std::sqrt(5.0));
    const double step_c = std::cos(two_pi * golden), step_s = std::sin(two_pi * golden);
    double pc = 1.0, ps = 0.0;
    Real sum = zero;
    uint64_t traced = 0;
    for (uint32_t k = 0; k < n; ++k) {
        Real u = Real(S((double(k) + 0.5) / double(n))) + shift_u;
        u = u - num::floor(u);
        const Real cos_t = one - u * (one - cos_max);
        const Real sin_t = num::sqrt(num::max(one - cos_t * cos_t, zero));
        const Real cp = Real(S(pc)), sp = Real(S(ps));
        const Real cos_p = cp * rot_c - sp * rot_s, sin_p = sp * rot_c + cp * rot_s;
        const Vec3<Real> w = l * cos_t + (t1 * cos_p + t2 * sin_p) * sin_t;
        // Nearer crossing of the ray P + t w with the sphere.
        const Real t_hit = d * cos_t - num::sqrt(num::max(r2 - d2 * (one - cos_t * cos_t), zero));
        const M on = lanes & (dot(ns, w) > zero);
        if (num::any(on)) {
            // Off the surface on the side w leaves to (as offset_origin in whitted.h).
            const Vec3<Real> so = P + ng * num::select(dot(ng, w) > zero, offset, -offset);
            const Real v = transmittance(g, so, w, t_hit, on);
            sum = sum + num::select(on, v, zero);
            traced += uint64_t(__builtin_popcount(num::bits(on)));
        }
        const double c = pc * step_c - ps * step_s;
        ps = ps * step_c + pc * step_s;
        pc = c;
    }
    *rays += traced;
    return sum * Real(S(1.0 / double(n)));
}

}  // namespace lmm::detail
