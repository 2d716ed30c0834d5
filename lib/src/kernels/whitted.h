// Whitted recursive ray tracing of one packet (SPEC section 2), with V(i,P) from shadow rays
// (RRTA) or from the light mesh (LMM, SPEC section 3). The ray tree is walked depth first with
// an explicit stack of pending packets; child packets keep their parents' lanes, so a lane's
// radiance accumulates in place. Per-lane data (normals, materials, D(P)) are gathered by lane
// from the hit primitives; everything else runs on whole packets.
#pragma once
#include "kernels/grid_traverse.h"
#include "kernels/light_mesh.h"
#include "lmm/render.h"

namespace lmm::detail {

template <class S>
struct SurfaceNormals {
    Vec3<S> ng, ns;  // outward geometric normal; shading normal (interpolated where smooth)
};

template <class S>
inline SurfaceNormals<S> surface_normals(const GridData<S>& g, const Prim<S>& p,
                                         const Vec3<S>& x) {
    switch (p.kind) {
        case prim_sphere: {
            const Vec3<S> n = (x - p.a) * (S(1) / p.b.x);
            return {n, n};
        }
        case prim_triangle: {
            const Vec3<S> ng = normalize(cross(p.b, p.c));
            if (p.first == no_normals) return {ng, ng};
            // Barycentric coordinates of x in the triangle's plane.
            const Vec3<S> w = x - p.a;
            const S d00 = dot(p.b, p.b), d01 = dot(p.b, p.c), d11 = dot(p.c, p.c);
            const S d20 = dot(w, p.b), d21 = dot(w, p.c);
            const S den = d00 * d11 - d01 * d01;
            const S b1 = (d11 * d20 - d01 * d21) / den, b2 = (d00 * d21 - d01 * d20) / den;
            const Vec3<S>* nv = g.normals + 3 * p.first;
            const Vec3<S> ns = normalize(nv[0] * (S(1) - b1 - b2) + nv[1] * b1 + nv[2] * b2);
            return {ng, ns};
        }
        case prim_polygon: return {p.a, p.a};
        default: {
            // The face nearest to x.
            const S dist[6] = {x.x - p.a.x, p.b.x - x.x, x.y - p.a.y,
                               p.b.y - x.y, x.z - p.a.z, p.b.z - x.z};
            int best = 0;
            for (int k = 1; k < 6; ++k)
                if (std::fabs(dist[k]) < std::fabs(dist[best])) best = k;
            Vec3<S> n(S(0), S(0), S(0));
            const S sgn = (best & 1) ? S(1) : S(-1);
            if (best < 2) n.x = sgn;
            else if (best < 4) n.y = sgn;
            else n.z = sgn;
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

template <class S>
struct TraceContext {
    const SceneDesc& scene;
    const GridData<S>& grid;
    const LightMeshData<S>* mesh;  // null for RRTA
    const RenderParams& params;
    RayStats& stats;
    LmmCounters lmm;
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

/// Radiance of a packet of rays (origin o, unit direction d, lanes `valid`).
template <class Real, class S = num::Scalar<Real>>
Vec3<Real> trace(TraceContext<S>& cx, const Vec3<Real>& o, const Vec3<Real>& d,
                 const num::Mask<Real>& valid) {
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
    alignas(64) S kd[L], ks[L], shine[L], tr[L], ior[L], cr[L], cg[L], cb[L], lit_any[L];
    alignas(64) S px[L], py[L], pz[L], prim_id[L];
    alignas(64) S vbar[max_lights][L];
    alignas(64) S use_mesh[L], outside[L];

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
        for (int k = 0; k < L; ++k) {
            const bool on = (hits >> k) & 1;
            const Prim<S>& p = g.prims[on ? uint32_t(prim_id[k]) : 0];
            const SurfaceNormals<S> nn = surface_normals(g, p, Vec3<S>(px[k], py[k], pz[k]));
            ngx[k] = nn.ng.x, ngy[k] = nn.ng.y, ngz[k] = nn.ng.z;
            nsx[k] = nn.ns.x, nsy[k] = nn.ns.y, nsz[k] = nn.ns.z;
            const Material& mt = sc.materials[p.material];
            kd[k] = S(mt.kd), ks[k] = S(mt.ks), shine[k] = S(mt.shine), tr[k] = S(mt.t);
            ior[k] = S(mt.ior), cr[k] = S(mt.colour.x), cg[k] = S(mt.colour.y);
            cb[k] = S(mt.colour.z);
        }
        Vec3<Real> ng(num::load<Real>(ngx), num::load<Real>(ngy), num::load<Real>(ngz));
        Vec3<Real> ns(num::load<Real>(nsx), num::load<Real>(nsy), num::load<Real>(nsz));
        // Turn both normals towards the incoming ray; the ray enters a transmitter where it
        // meets the outward normal.
        const M entering = dot(ng, ray.d) < zero;
        ng = select(entering, ng, -ng);
        ns = select(entering, ns, -ns);
        const Vec3<Real> v = -ray.d;
        const Real Kd = num::load<Real>(kd), Ks = num::load<Real>(ks);
        const Real Shine = num::load<Real>(shine), T = num::load<Real>(tr);
        const Vec3<Real> colour(num::load<Real>(cr), num::load<Real>(cg), num::load<Real>(cb));
        const Vec3<Real> diffuse = colour * Kd;
        Vec3<Real> u = diffuse * Real(S(cx.params.ambient));

        // LMM: D(P) once per point, for the points where some light has n.l > 0.
        uint32_t from_mesh = 0;
        if (cx.mesh) {
            M some_lit(false);
            for (uint32_t li = 0; li < sc.light_count; ++li) {
                const Float3& lp = sc.lights[li].position;
                const Vec3<Real> l = Vec3<Real>(Vec3<S>(S(lp.x), S(lp.y), S(lp.z))) - P;
                some_lit = some_lit | (dot(ns, l) > zero);
            }
            num::store(num::select(some_lit, one, zero), lit_any);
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
            uint32_t need = 0;
            for (int k = 0; k < L; ++k) {
                use_mesh[k] = S(0);
                if (((hits >> k) & 1) && lit_any[k] != S(0)) need |= 1u << k;
            }
            // Lanes on one primitive and side share one probe of their neighbourhoods and one
            // near-primitive list.
            NearList group_near[L];
            int lane_group[L];
            int groups = 0;
            for (int k = 0; k < L; ++k) lane_group[k] = -1;
            for (uint32_t todo = cx.params.lmm_shortcuts && L > 1 ? need : 0; todo;) {
                const int k0 = __builtin_ctz(todo);
                uint32_t group = 0;
                for (uint32_t b = todo; b; b &= b - 1) {
                    const int k = __builtin_ctz(b);
                    if (prim_id[k] == prim_id[k0] && outside[k] == outside[k0]) group |= 1u << k;
                }
                todo &= ~group;
                if (__builtin_popcount(group) < 2) continue;
                const uint32_t settled =
                    lmm_group_probe<Real>(g, *cx.mesh, P, ns, group, uint32_t(prim_id[k0]),
                                          own_mode(k0), vbar, group_near[groups], cx.lmm);
                for (uint32_t b = group & ~settled; b; b &= b - 1)
                    lane_group[__builtin_ctz(b)] = groups;
                ++groups;
                for (uint32_t b = settled; b; b &= b - 1) use_mesh[__builtin_ctz(b)] = S(1);
                from_mesh |= settled;
                need &= ~settled;
            }
            S vb[max_lights];
            for (int k = 0; k < L; ++k) {
                if (!((need >> k) & 1)) continue;
                const uint32_t own = uint32_t(prim_id[k]);
                const int m = lmm_visibility<Real>(
                    g, *cx.mesh, Vec3<S>(px[k], py[k], pz[k]), Vec3<S>(nsx[k], nsy[k], nsz[k]),
                    Vec3<S>(ngx[k], ngy[k], ngz[k]), own, own_mode(k), cx.params.lmm_shortcuts,
                    lane_group[k] < 0 ? nullptr : &group_near[lane_group[k]], vb, cx.lmm);
                if (m == 0) continue;
                use_mesh[k] = S(1);
                from_mesh |= 1u << k;
                for (uint32_t li = 0; li < sc.light_count; ++li) vbar[li][k] = vb[li];
            }
        }
        const M mesh_lanes = from_mesh ? (num::load<Real>(use_mesh) > zero) : M(false);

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
            if (num::any(rays)) {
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
        const Real eta = num::select(entering, one / num::load<Real>(ior), num::load<Real>(ior));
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
