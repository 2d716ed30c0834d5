// Whitted recursive ray tracing of one packet (SPEC section 2), with V(i,P) from shadow rays
// (RRTA) or from the light mesh (LMM, SPEC section 3). The ray tree is walked depth first with
// an explicit stack of pending packets; child packets keep their parents' lanes, so a lane's
// radiance accumulates in place. Per-lane data (normals, materials, D(P)) are gathered by lane
// from the hit primitives; everything else runs on whole packets.
#pragma once
#include "kernels/area_light.h"
#include "kernels/grid_traverse.h"
#include "kernels/light_mesh.h"
#include "lmm/render.h"

namespace lmm::detail {

template <class Real>
struct SurfaceNormals {
    Vec3<Real> ng, ns;  // outward geometric normal; shading normal (interpolated where smooth)
};

/// Normals of primitive p at points x (a packet of points on it).
template <class Real, class S>
inline SurfaceNormals<Real> surface_normals(const GridData<S>& g, const Prim<S>& p,
                                            const Vec3<Real>& x) {
    const Real zero = num::constant<Real>(0.0), one = num::constant<Real>(1.0);
    switch (p.kind) {
        case prim_sphere: {
            const Vec3<Real> n = (x - Vec3<Real>(p.a)) * Real(S(1) / p.b.x);
            return {n, n};
        }
        case prim_triangle: {
            const Vec3<Real> ng(normalize(cross(p.b, p.c)));
            if (p.first == no_normals) return {ng, ng};
            // Barycentric coordinates of x in the triangle's plane.
            const Vec3<Real> w = x - Vec3<Real>(p.a), e1(p.b), e2(p.c);
            const S d00 = dot(p.b, p.b), d01 = dot(p.b, p.c), d11 = dot(p.c, p.c);
            const Real d20 = dot(w, e1), d21 = dot(w, e2);
            const Real inv_den = Real(S(1) / (d00 * d11 - d01 * d01));
            const Real b1 = (Real(d11) * d20 - Real(d01) * d21) * inv_den;
            const Real b2 = (Real(d00) * d21 - Real(d01) * d20) * inv_den;
            const Vec3<S>* nv = g.normals + 3 * p.first;
            const Vec3<Real> ns = normalize(Vec3<Real>(nv[0]) * (one - b1 - b2) +
                                            Vec3<Real>(nv[1]) * b1 + Vec3<Real>(nv[2]) * b2);
            return {ng, ns};
        }
        case prim_polygon: return {Vec3<Real>(p.a), Vec3<Real>(p.a)};
        default: {
            // The face nearest to x (the first of equals, in the order -x +x -y +y -z +z).
            const Real dist[6] = {num::abs(x.x - Real(p.a.x)), num::abs(Real(p.b.x) - x.x),
                                  num::abs(x.y - Real(p.a.y)), num::abs(Real(p.b.y) - x.y),
                                  num::abs(x.z - Real(p.a.z)), num::abs(Real(p.b.z) - x.z)};
            Real best = dist[0];
            Vec3<Real> n(-one, zero, zero);
            for (int k = 1; k < 6; ++k) {
                const num::Mask<Real> closer = dist[k] < best;
                const Real sgn = (k & 1) ? one : -one;
                const Vec3<Real> face(k < 2 ? sgn : zero, (k >= 2 && k < 4) ? sgn : zero,
                                      k >= 4 ? sgn : zero);
                n = select(closer, face, n);
                best = num::select(closer, dist[k], best);
            }
            return {n, n};
        }
    }
}

/// Secondary ray origin: off the surface along the normal, on the side the ray leaves to.
template <class Real>
inline Vec3<Real> offset_origin(const Vec3<Real>& p, const Vec3<Real>& n, const Vec3<Real>& dir,
                                const Real& offset) {
    const Real s = num::select(dot(n, dir) > num::constant<Real>(0.0), offset, -offset);
    return p + n * s;
}

/// The widest packet the kernels see (16 floats: AVX-512).
constexpr int max_packet_lanes = 16;

template <class S>
struct TraceContext {
    const SceneDesc& scene;
    const GridData<S>& grid;
    const LightMeshData<S>* mesh;  // null for RRTA
    const RenderParams& params;
    RayStats& stats;
    LmmCounters lmm;
    NearList group_near[max_packet_lanes];  // near list of each group of a packet
};

enum RayKind : int { ray_eye = 0, ray_reflect = 1, ray_refract = 2 };

template <class Real>
struct PendingRay {
    Vec3<Real> o, d;
    Real weight;
    num::Mask<Real> valid;
    int depth, kind;
};

inline uint64_t popcount(uint32_t bits) { return uint64_t(__builtin_popcount(bits)); }

/// Radiance of a packet of rays (origin o, unit direction d, lanes `valid`); `pixel` numbers
/// each lane's image sample (it seeds area-light sampling).
template <class Real, class S = num::Scalar<Real>>
Vec3<Real> trace(TraceContext<S>& cx, const Vec3<Real>& o, const Vec3<Real>& d,
                 const num::Mask<Real>& valid, const Real& pixel = num::constant<Real>(0.0)) {
    using M = num::Mask<Real>;
    constexpr int L = num::lanes<Real>;
    const Real zero = num::constant<Real>(0.0), one = num::constant<Real>(1.0);
    const GridData<S>& g = cx.grid;
    const SceneDesc& sc = cx.scene;
    const Real offset(g.spawn_offset);
    const Vec3<Real> background(Vec3<S>(S(sc.background.x), S(sc.background.y),
                                        S(sc.background.z)));
    const bool spd = cx.params.spd_corners;
    const int depth_limit = int(cx.params.max_depth);

    // Depth-first: each step pops one packet and pushes at most two, so depth + 1 entries.
    PendingRay<Real> stack[LMM_MAX_DEPTH + 1];
    int top = 0;
    stack[top++] = {o, d, one, valid, 1, ray_eye};
    Vec3<Real> radiance(zero, zero, zero);

    alignas(64) S ngx[L], ngy[L], ngz[L], nsx[L], nsy[L], nsz[L];
    alignas(64) S px[L], py[L], pz[L], prim_id[L];
    alignas(64) S vbar[max_lights][L];
    alignas(64) S outside[L];

    while (top > 0) {
        const PendingRay<Real> ray = stack[--top];
        const uint32_t traced = num::bits(ray.valid);
        if (ray.kind == ray_eye) cx.stats.eye_rays += popcount(traced);
        else if (ray.kind == ray_reflect) cx.stats.reflect_rays += popcount(traced);
        else cx.stats.refract_rays += popcount(traced);

        const ClosestHit<Real> hit =
            closest_hit(g, ray.o, ray.d, num::infinity<Real>(), ray.valid);
        const M hitm = ray.valid & (hit.prim >= zero);
        radiance = select(ray.valid & !hitm, radiance + background * ray.weight, radiance);
        const uint32_t hits = num::bits(hitm);
        if (ray.kind == ray_eye) cx.stats.eye_hit_rays += popcount(hits);
        if (!hits) continue;

        const Vec3<Real> P = ray.o + ray.d * hit.t;
        num::store(P.x, px), num::store(P.y, py), num::store(P.z, pz);
        num::store(hit.prim, prim_id);
        // Normals and materials per primitive hit: the lanes on one primitive (usually most
        // of a packet) take them in one packet operation; past two primitives the rest go lane
        // by lane, which costs less when a packet is spread over many small primitives.
        Vec3<Real> ng(zero, zero, zero), ns(zero, zero, zero);
        Real Kd = zero, Ks = zero, Shine = zero, T = zero, Ior = one;
        Vec3<Real> colour(zero, zero, zero);
        uint32_t todo = hits;
        for (int group = 0; todo && group < 2; ++group) {
            const S id = prim_id[__builtin_ctz(todo)];
            const M on = hitm & (hit.prim == Real(id));
            todo &= ~num::bits(on);
            const Prim<S>& p = g.prims[uint32_t(id)];
            const SurfaceNormals<Real> nn = surface_normals(g, p, P);
            ng = select(on, nn.ng, ng);
            ns = select(on, nn.ns, ns);
            const Material& mt = sc.materials[p.material];
            Kd = num::select(on, Real(S(mt.kd)), Kd), Ks = num::select(on, Real(S(mt.ks)), Ks);
            Shine = num::select(on, Real(S(mt.shine)), Shine);
            T = num::select(on, Real(S(mt.t)), T), Ior = num::select(on, Real(S(mt.ior)), Ior);
            colour = select(on, Vec3<Real>(Vec3<S>(S(mt.colour.x), S(mt.colour.y),
                                                   S(mt.colour.z))),
                            colour);
        }
        if (todo) {
            alignas(64) S a[14][L];
            for (uint32_t b = todo; b; b &= b - 1) {
                const int k = __builtin_ctz(b);
                const Prim<S>& p = g.prims[uint32_t(prim_id[k])];
                const SurfaceNormals<S> nn = surface_normals(g, p, Vec3<S>(px[k], py[k], pz[k]));
                const Material& mt = sc.materials[p.material];
                const S v[14] = {nn.ng.x, nn.ng.y, nn.ng.z, nn.ns.x, nn.ns.y, nn.ns.z,
                                 S(mt.kd), S(mt.ks), S(mt.shine), S(mt.t), S(mt.ior),
                                 S(mt.colour.x), S(mt.colour.y), S(mt.colour.z)};
                for (int f = 0; f < 14; ++f) a[f][k] = v[f];
            }
            const M rest = num::mask_from_bits<Real>(todo);
            auto field = [&](int f, const Real& old) { return num::select(rest, num::load<Real>(a[f]), old); };
            ng = Vec3<Real>(field(0, ng.x), field(1, ng.y), field(2, ng.z));
            ns = Vec3<Real>(field(3, ns.x), field(4, ns.y), field(5, ns.z));
            Kd = field(6, Kd), Ks = field(7, Ks), Shine = field(8, Shine), T = field(9, T);
            Ior = field(10, Ior);
            colour = Vec3<Real>(field(11, colour.x), field(12, colour.y), field(13, colour.z));
        }
        // Turn both normals towards the incoming ray; the ray enters a transmitter where it
        // meets the outward normal.
        const M entering = dot(ng, ray.d) < zero;
        ng = select(entering, ng, -ng);
        ns = select(entering, ns, -ns);
        const Vec3<Real> v = -ray.d;
        const Vec3<Real> diffuse = colour * Kd;
        Vec3<Real> u = diffuse * Real(S(cx.params.ambient));

        // LMM: D(P) once per point, for the points where some light has n.l > 0.
        uint32_t from_mesh = 0;
        if (cx.mesh) {
            M some_lit(false);
            // The lanes that need each light's visibility (up to 32 lights): the shading below
            // uses it only where n.l > 0 (here with a margin far above the rounding of either
            // n.l). A group's common bytes need agree only on the lights some lane needs; the
            // others' vbar is never read (an exact shortcut: a sphere's points near a light's
            // terminator have mixed bytes for the light behind them).
            uint32_t needs[32];
            const uint32_t masked_lights =
                cx.params.lmm_shortcuts && L > 1 && sc.light_count <= 32 ? sc.light_count : 0;
            for (uint32_t li = 0; li < sc.light_count; ++li) {
                const Float3& lp = sc.lights[li].position;
                const Vec3<Real> l = Vec3<Real>(Vec3<S>(S(lp.x), S(lp.y), S(lp.z))) - P;
                const Real nl = dot(ns, l);
                some_lit = some_lit | (nl > zero);
                if (li < masked_lights) {
                    const Real margin =
                        Real(S(1e-4)) * (num::abs(l.x) + num::abs(l.y) + num::abs(l.z));
                    needs[li] = num::bits(nl > -margin);
                }
            }
            auto lights_needed = [&](uint32_t lanes) {
                if (!masked_lights) return ~0u;
                uint32_t m = 0;
                for (uint32_t li = 0; li < masked_lights; ++li)
                    if (needs[li] & lanes) m |= 1u << li;
                return m;
            };
            num::store(num::select(entering, one, zero), outside);
            num::store(ng.x, ngx), num::store(ng.y, ngy), num::store(ng.z, ngz);
            num::store(ns.x, nsx), num::store(ns.y, nsy), num::store(ns.z, nsz);
            auto own_mode = [&](int k) {
                const Prim<S>& op = g.prims[uint32_t(prim_id[k])];
                if (op.kind == prim_triangle && op.first != no_normals) return int(own_tested);
                if ((op.kind == prim_sphere || op.kind == prim_box) && outside[k] == S(0))
                    return int(own_blocks_outside);
                return int(own_free);
            };
            uint32_t need = hits & num::bits(some_lit);
            // Lanes on one primitive and side share one probe of their neighbourhoods and one
            // near-primitive list.
            static_assert(L <= max_packet_lanes, "a group per lane");
            NearList* group_near = cx.group_near;
            uint32_t group_left[L];  // lanes of each group the probe left
            int groups = 0;
            const Real prim_v = num::load<Real>(prim_id), outside_v = num::load<Real>(outside);
            for (uint32_t todo = cx.params.lmm_shortcuts && L > 1 ? need : 0; todo;) {
                const int k0 = __builtin_ctz(todo);
                const uint32_t group = todo & num::bits((prim_v == Real(prim_id[k0])) &
                                                        (outside_v == Real(outside[k0])));
                todo &= ~group;
                if (__builtin_popcount(group) < 2) continue;
                group_near[groups].lights_needed = lights_needed(group);
                const uint32_t settled =
                    lmm_group_probe<Real>(g, *cx.mesh, P, ns, ng, group, uint32_t(prim_id[k0]),
                                          own_mode(k0), vbar, group_near[groups], cx.lmm);
                group_left[groups++] = group & ~settled;
                from_mesh |= settled;
                need &= ~settled;
            }
            S vb[max_lights];
            // The near list of lane k's group, if the probe saw it.
            auto group_of = [&](int k) -> const NearList* {
                for (int gi = 0; gi < groups; ++gi)
                    if ((group_left[gi] >> k) & 1) return &group_near[gi];
                return nullptr;
            };
            auto one_point = [&](int k) {
                const uint32_t own = uint32_t(prim_id[k]);
                const int m = lmm_visibility<Real>(
                    g, *cx.mesh, Vec3<S>(px[k], py[k], pz[k]), Vec3<S>(nsx[k], nsy[k], nsz[k]),
                    Vec3<S>(ngx[k], ngy[k], ngz[k]), own, own_mode(k), cx.params.lmm_shortcuts,
                    group_of(k), vb, cx.lmm);
                if (m == 0) return;
                from_mesh |= 1u << k;
                for (uint32_t li = 0; li < sc.light_count; ++li) vbar[li][k] = vb[li];
            };
            // Three or more points of a group left: D(P) of all of them in one pass over the
            // nodes within reach of their box (group_literal), unless more primitives are near
            // than a near list holds (then their segments walk the grid, point by point).
            for (int gi = 0; gi < groups; ++gi) {
                const uint32_t left = group_left[gi];
                if (__builtin_popcount(left) < 3 || group_near[gi].count < 0) continue;
                const int k0 = __builtin_ctz(left);
                Vec3<S> plo, phi, n0;
                S dmin;
                lanes_box<Real>(px, py, pz, left, &plo, &phi);
                const bool planar =
                    lanes_share_plane<Real>(px, py, pz, nsx, nsy, nsz, left, &n0, &dmin);
                const int om = own_mode(k0);
                from_mesh |= group_literal<Real>(
                    g, *cx.mesh, plo, phi, planar ? &n0 : nullptr, dmin, group_near[gi], P, ns,
                    ng, left, om == own_blocks_outside ? &g.prims[uint32_t(prim_id[k0])] : nullptr,
                    vbar, cx.lmm);
                need &= ~left;
            }
            for (uint32_t b = need; b; b &= b - 1) one_point(__builtin_ctz(b));
        }
        const M mesh_lanes = from_mesh ? num::mask_from_bits<Real>(from_mesh) : M(false);

        for (uint32_t li = 0; li < sc.light_count; ++li) {
            const PointLight& light = sc.lights[li];
            const Vec3<Real> to =
                Vec3<Real>(Vec3<S>(S(light.position.x), S(light.position.y),
                                   S(light.position.z))) - P;
            const Real dist = length(to);
            const Vec3<Real> l = to * (one / dist);
            const Real ndl = dot(ns, l);
            const M lit = hitm & (ndl > zero);
            if (num::none(lit)) continue;
            Real vis = zero;
            const M rays = from_mesh ? (lit & !mesh_lanes) : lit;
            if (cx.params.light_samples && num::any(rays)) {
                const Vec3<S> centre(S(light.position.x), S(light.position.y),
                                     S(light.position.z));
                vis = area_light_visibility(g, cx.params, centre, li, ray.depth, P, ng, ns,
                                            pixel, offset, rays, &cx.stats.shadow_rays);
            } else if (num::any(rays)) {
                const Vec3<Real> so = offset_origin(P, ng, l, offset);
                const Real sdist = length(Vec3<Real>(Vec3<S>(S(light.position.x),
                                                             S(light.position.y),
                                                             S(light.position.z))) - so);
                vis = transmittance(g, so, l, sdist, rays);
                cx.stats.shadow_rays += popcount(num::bits(rays));
            }
            if (from_mesh) vis = num::select(mesh_lanes, num::load<Real>(vbar[li]), vis);
            const Vec3<Real> refl = ns * (num::constant<Real>(2.0) * ndl) - l;
            const Real rv = num::max(dot(refl, v), zero);
            const Real spec = Ks * num::pow(rv, Shine);
            const Vec3<Real> I(Vec3<S>(S(light.intensity.x), S(light.intensity.y),
                                       S(light.intensity.z)));
            const Vec3<Real> omega = mul(I, diffuse * ndl + Vec3<Real>(spec, spec, spec));
            u = select(lit, u + omega * vis, u);
        }
        radiance = select(hitm, radiance + u * ray.weight, radiance);

        if (ray.depth >= depth_limit) continue;
        // Children: reflection on Ks > 0 or T > 0, refraction on T > 0 (Snell); on total
        // internal reflection the reflected ray alone carries Ks + T.
        const M transmitter = hitm & (T > zero);
        const M reflector = hitm & ((Ks > zero) | transmitter);
        if (num::none(reflector)) continue;
        const Real cosi = dot(ns, v);
        const Real eta = num::select(entering, one / Ior, Ior);
        const Real k = one - eta * eta * (one - cosi * cosi);
        const M tir = transmitter & (k < zero);
        const M refracts = transmitter & !tir;
        cx.stats.tir_events += popcount(num::bits(tir));
        if (num::any(refracts)) {
            const Vec3<Real> td =
                normalize(ns * (eta * cosi - num::sqrt(num::max(k, zero))) - v * eta);
            const Real w = ray.weight * T;
            const M on = spd ? refracts : (refracts & (w > zero));
            if (num::any(on))
                stack[top++] = {offset_origin(P, ng, td, offset), td, w, on, ray.depth + 1,
                                ray_refract};
        }
        const Vec3<Real> rd = normalize(ray.d - ns * (num::constant<Real>(2.0) * dot(ns, ray.d)));
        const Real w = ray.weight * num::select(tir, Ks + T, Ks);
        const M on = spd ? reflector : (reflector & (w > zero));
        if (num::any(on))
            stack[top++] = {offset_origin(P, ng, rd, offset), rd, w, on, ray.depth + 1,
                            ray_reflect};
    }
    return radiance;
}

}  // namespace lmm::detail
