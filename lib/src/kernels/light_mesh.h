// Light mesh kernels (SPEC section 3): node visibility for a range of bricks, and the
// interpolation set D(P) of a shaded point (algorithm Psi of the paper) with its mean node
// visibility per light. The node segment tests of one point form a packet (lanes = nodes).
//
// Exact shortcut: when every candidate node (steps 1-2 passed) stores the same byte for every
// light, the mean over D(P) does not depend on which nodes step 3 drops, so the first visible
// node settles it; vbar is then q / 255, bit for bit the literal sum / (255 m).
#pragma once
#include "geom/light_mesh_data.h"
#include "kernels/grid_traverse.h"
#include "lmm/config.h"
#include "lmm/light_mesh.h"

namespace lmm::detail {

/// Lane numbers 0, 1, 2, ...: masks the tail of a partial packet.
template <class Real>
inline Real lane_ids() {
    alignas(64) num::Scalar<Real> ids[64];
    for (int i = 0; i < num::lanes<Real>; ++i) ids[i] = num::Scalar<Real>(i);
    return num::load<Real>(ids);
}

template <class Real, class S = num::Scalar<Real>>
void light_mesh_compute_bricks(const SceneDesc& s, const GridData<S>& g, LightMeshData<S>& m,
                               uint32_t b0, uint32_t b1) {
    constexpr int L = num::lanes<Real>;
    alignas(64) S xs[64 + L], ys[64 + L], zs[64 + L], qs[L];
    uint32_t index[64];
    const Real ids = lane_ids<Real>();
    for (uint32_t ub = b0; ub < b1; ++ub) {
        const int32_t* bc = m.brick_coord + 3 * ub;
        const uint64_t mask = m.node_mask[ub];
        int n = 0;
        for (int nb = 0; nb < 64; ++nb) {
            if (!((mask >> nb) & 1)) continue;
            const Vec3<S> x = m.node(4 * bc[0] + (nb & 3), 4 * bc[1] + ((nb >> 2) & 3),
                                     4 * bc[2] + (nb >> 4));
            xs[n] = x.x, ys[n] = x.y, zs[n] = x.z;
            index[n] = m.node_first[ub] + uint32_t(n);
            ++n;
        }
        for (int k = n; k < n + L; ++k) xs[k] = xs[0], ys[k] = ys[0], zs[k] = zs[0];
        for (int base = 0; base < n; base += L) {
            const Vec3<Real> x(num::load<Real>(xs + base), num::load<Real>(ys + base),
                               num::load<Real>(zs + base));
            const num::Mask<Real> valid = ids < Real(S(n - base));
            for (uint32_t li = 0; li < m.lights; ++li) {
                const Float3& lp = s.lights[li].position;
                const Vec3<Real> to = Vec3<Real>(Vec3<S>(S(lp.x), S(lp.y), S(lp.z))) - x;
                const Real dist = length(to);
                const Vec3<Real> dir = to * (num::constant<Real>(1.0) / dist);
                const Real v = transmittance(g, x, dir, dist, valid);
                num::store(quantize_visibility(v), qs);
                for (int k = 0; k < L && base + k < n; ++k)
                    m.q[size_t(index[base + k]) * m.lights + li] = uint8_t(qs[k]);
            }
        }
    }
}

/// Candidate nodes of a point are at most (2 kI + 1)^3 (the lattice points of a cube of edge
/// 2r).
constexpr int max_candidates = 9 * 9 * 9;

struct LmmCounters {
    uint64_t points = 0, fallbacks = 0, nodes = 0, full_points = 0, node_tests = 0;
};

/// D(P) for point P with shading normal n (facing the ray) and geometric normal ng (same
/// side). Returns m, 0 for the fallback; fills vbar[light]. With shortcuts a uniform point
/// returns m = 1 after its first visible node.
template <class Real, class S = num::Scalar<Real>>
int lmm_visibility(const GridData<S>& g, const LightMeshData<S>& lm, const Vec3<S>& P,
                   const Vec3<S>& n, const Vec3<S>& ng, bool shortcuts, S* vbar,
                   LmmCounters& cnt) {
    constexpr int L = num::lanes<Real>;
    alignas(64) S xs[max_candidates + L], ys[max_candidates + L], zs[max_candidates + L];
    const uint8_t* qp[max_candidates];
    int32_t lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
        const S rel = P[a] - lm.origin[a];
        lo[a] = int32_t(std::ceil((rel - lm.r) / lm.h));
        hi[a] = int32_t(std::floor((rel + lm.r) / lm.h));
        lo[a] = lo[a] < 0 ? 0 : lo[a];
        hi[a] = hi[a] > lm.dims[a] - 1 ? lm.dims[a] - 1 : hi[a];
    }
    int nc = 0;
    bool uniform = shortcuts;
    for (int32_t k = lo[2]; k <= hi[2]; ++k)
        for (int32_t j = lo[1]; j <= hi[1]; ++j)
            for (int32_t i = lo[0]; i <= hi[0]; ++i) {
                const Vec3<S> x = lm.node(i, j, k);
                const Vec3<S> dx = x - P;
                if (dot(dx, dx) > lm.r2 || dot(dx, n) <= lm.eps) continue;
                const int64_t id = lm.find(i, j, k);
                if (id < 0) continue;
                xs[nc] = x.x, ys[nc] = x.y, zs[nc] = x.z;
                qp[nc] = lm.q + size_t(id) * lm.lights;
                if (uniform && nc > 0)
                    for (uint32_t li = 0; li < lm.lights; ++li)
                        uniform = uniform && qp[nc][li] == qp[0][li];
                ++nc;
            }
    ++cnt.points;
    if (nc == 0) {
        ++cnt.fallbacks;
        return 0;
    }
    for (int k = nc; k < nc + L; ++k) xs[k] = xs[0], ys[k] = ys[0], zs[k] = zs[0];
    const Vec3<S> o = P + ng * g.spawn_offset;
    const Vec3<Real> ov(o);
    const Real ids = lane_ids<Real>();
    uint32_t sum[max_lights] = {};
    int m = 0;
    for (int base = 0; base < nc; base += L) {
        const Vec3<Real> x(num::load<Real>(xs + base), num::load<Real>(ys + base),
                           num::load<Real>(zs + base));
        const num::Mask<Real> valid = ids < Real(S(nc - base));
        const Vec3<Real> d = x - ov;
        const Real len = length(d);
        const Vec3<Real> dir = d * (num::constant<Real>(1.0) / len);
        uint32_t seen = num::bits(valid & !occluded(g, ov, dir, len, valid));
        cnt.node_tests += uint64_t(nc - base < L ? nc - base : L);
        if (uniform) {
            if (!seen) continue;
            for (uint32_t li = 0; li < lm.lights; ++li) vbar[li] = S(qp[0][li]) / S(255);
            return 1;
        }
        for (; seen; seen &= seen - 1) {
            const uint8_t* q = qp[base + __builtin_ctz(seen)];
            for (uint32_t li = 0; li < lm.lights; ++li) sum[li] += q[li];
            ++m;
        }
    }
    if (m == 0) {
        ++cnt.fallbacks;
        return 0;
    }
    ++cnt.full_points;
    cnt.nodes += uint64_t(m);
    for (uint32_t li = 0; li < lm.lights; ++li) vbar[li] = S(sum[li]) / S(255 * m);
    return m;
}

}  // namespace lmm::detail
