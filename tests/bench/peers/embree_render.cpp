#include "embree_render.h"

#include <chrono>
#include <cmath>

#include <glm/glm.hpp>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include "render_job.h"

namespace lmm::peers {
namespace {

using glm::vec3;

vec3 fv(const Float3& f) { return {f.x, f.y, f.z}; }

/// lmm's camera (lib/src/kernels/render_impl.h, SPEC 1), in float like its simd path.
struct CameraFrame {
    vec3 from, fwd, right, up;
    float spacing, half_w, half_h;
    vec3 dir(float col, float row) const {
        return glm::normalize(fwd + right * ((col - half_w) * spacing) +
                              up * ((half_h - row) * spacing));
    }
};

CameraFrame camera_frame(const Camera& c) {
    CameraFrame f;
    f.from = fv(c.from);
    f.fwd = glm::normalize(fv(c.at) - f.from);
    f.right = glm::normalize(glm::cross(f.fwd, fv(c.up)));
    f.up = glm::normalize(glm::cross(f.right, f.fwd));
    const double half_angle = double(c.angle_deg) * 3.14159265358979323846 / 360.0;
    f.spacing = float(2.0 * std::tan(half_angle) / double(c.height - 1));
    f.half_w = float(0.5 * double(c.width - 1));
    f.half_h = float(0.5 * double(c.height - 1));
    return f;
}

/// A shaded surface point: normals turned towards the incoming ray, as lmm turns them.
struct Surface {
    vec3 p, ng, ns;
    bool entering;
    const Material* m;
};

Surface surface(const EmbreeScene& es, const SceneDesc& sc, const vec3& o, const vec3& d,
                float t, unsigned geom, unsigned prim, float u, float v) {
    Surface s;
    s.p = o + d * t;
    const GeomInfo& g = es.geoms[geom];
    if (g.kind == GeomKind::spheres) {
        const SphereRec& q = es.spheres[g.index[prim]];
        s.ng = s.ns = (s.p - q.centre) * (1.0f / q.radius);
        s.m = &sc.materials[q.material];
    } else {
        const TriangleRec& q = es.triangles[g.index[prim]];
        s.ng = glm::normalize(glm::cross(q.e1, q.e2));
        s.ns = q.smooth ? glm::normalize(q.normals[0] * (1 - u - v) + q.normals[1] * u +
                                         q.normals[2] * v)
                        : s.ng;
        s.m = &sc.materials[q.material];
    }
    s.entering = glm::dot(s.ng, d) < 0;
    if (!s.entering) s.ng = -s.ng, s.ns = -s.ns;
    return s;
}

vec3 offset_origin(const vec3& p, const vec3& n, const vec3& dir, float off) {
    return p + n * (glm::dot(n, dir) > 0 ? off : -off);
}

/// Integer hash (a 32-bit avalanche mix) for the stratified jitter: reproducible per pixel.
uint32_t mix32(uint32_t x) {
    x ^= x >> 16, x *= 0x7feb352dU;
    x ^= x >> 15, x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

float unit_float(uint32_t h) { return float(h >> 8) * (1.0f / 16777216.0f); }

/// Samples of one point towards one sphere light, in the cone it subtends.
struct ConeSampler {
    vec3 w, a, b;  // axis (to the centre) and two perpendicular unit vectors
    float cos_max, dist, radius;
    int n;         // n x n strata
    uint32_t key;

    ConeSampler(const vec3& to_centre, float d, float r, int strata, uint32_t k)
        : w(to_centre / d), dist(d), radius(r), n(strata), key(k) {
        const float sin_max = std::fmin(1.0f, r / d);
        cos_max = std::sqrt(std::fmax(0.0f, 1 - sin_max * sin_max));
        // Orthonormal basis around w (Duff et al. 2017).
        const float sg = std::copysign(1.0f, w.z);
        const float e = -1.0f / (sg + w.z), f = w.x * w.y * e;
        a = vec3(1 + sg * w.x * w.x * e, sg * f, -sg * w.x);
        b = vec3(f, sg + w.y * w.y * e, -w.y);
    }
    /// Direction of sample k and the distance to the light sphere along it.
    void sample(int k, vec3* dir, float* tfar) const {
        const uint32_t h = mix32(key ^ mix32(uint32_t(k) * 0x9e3779b9U));
        const float xi1 = (float(k % n) + unit_float(h)) / float(n);
        const float xi2 = (float(k / n) + unit_float(mix32(h))) / float(n);
        const float ct = 1 - xi1 * (1 - cos_max);
        const float st = std::sqrt(std::fmax(0.0f, 1 - ct * ct));
        const float phi = 6.2831853071795864f * xi2;
        *dir = a * (std::cos(phi) * st) + b * (std::sin(phi) * st) + w * ct;
        const float disc = radius * radius - dist * dist * st * st;
        *tfar = dist * ct - std::sqrt(std::fmax(0.0f, disc));
    }
};

struct Tracer {
    const EmbreeScene& es;
    const SceneDesc& sc;
    const EmbreeRenderOptions& o;
    EmbreeCounts& counts;
    int strata = 0;  // sqrt(area_samples)

    void init_ray(RTCRay* r, const vec3& org, const vec3& dir, float tfar, unsigned id) const {
        r->org_x = org.x, r->org_y = org.y, r->org_z = org.z, r->tnear = 0;
        r->dir_x = dir.x, r->dir_y = dir.y, r->dir_z = dir.z, r->time = 0;
        r->tfar = tfar, r->mask = 0xFFFFFFFFu, r->id = id, r->flags = 0;
    }

    /// Product of T along origin + t dir, t in (0, tfar), one rtcOccluded1.
    float transmittance1(const vec3& org, const vec3& dir, float tfar) const {
        float trans = 1;
        ShadowContext cx;
        rtcInitIntersectContext(&cx.base);
        cx.transmittance = &trans;
        RTCRay r;
        init_ray(&r, org, dir, tfar, 0);
        rtcOccluded1(es.scene, &cx.base, &r);
        ++counts.shadow_rays;
        return r.tfar < 0 ? 0.0f : trans;
    }

    /// V_R of light li at s by N samples, single rays or packets of 16 samples.
    float area_visibility(const Surface& s, const vec3& to, float dist, uint32_t key) const {
        const ConeSampler cs(to, dist, o.area_radius, strata, key);
        const vec3 so = offset_origin(s.p, s.ng, to, es.spawn_offset);
        const int n = o.area_samples;
        float sum = 0;
        if (o.mode == TraceMode::single || n < 16) {
            for (int k = 0; k < n; ++k) {
                vec3 dir;
                float tfar;
                cs.sample(k, &dir, &tfar);
                sum += transmittance1(so, dir, tfar);
            }
            return sum / float(n);
        }
        alignas(64) RTCRay16 r;
        alignas(64) int valid[16];
        alignas(64) float trans[16];
        ShadowContext cx;
        rtcInitIntersectContext(&cx.base);
        cx.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        cx.transmittance = trans;
        for (int k0 = 0; k0 < n; k0 += 16) {
            for (int j = 0; j < 16; ++j) {
                const int k = k0 + j;
                valid[j] = k < n ? -1 : 0;
                trans[j] = 1;
                vec3 dir(0, 0, 1);
                float tfar = 0;
                if (k < n) cs.sample(k, &dir, &tfar);
                r.org_x[j] = so.x, r.org_y[j] = so.y, r.org_z[j] = so.z, r.tnear[j] = 0;
                r.dir_x[j] = dir.x, r.dir_y[j] = dir.y, r.dir_z[j] = dir.z, r.time[j] = 0;
                r.tfar[j] = tfar, r.mask[j] = 0xFFFFFFFFu, r.id[j] = unsigned(j), r.flags[j] = 0;
            }
            rtcOccluded16(valid, es.scene, &cx.base, &r);
            for (int j = 0; j < 16 && k0 + j < n; ++j) sum += r.tfar[j] < 0 ? 0.0f : trans[j];
            counts.shadow_rays += uint64_t(std::min(16, n - k0));
        }
        return sum / float(n);
    }

    /// Ambient plus Omega * V of every light with n.l > 0 (SPEC 2), shadow rays one by one.
    vec3 direct1(const Surface& s, const vec3& d, uint32_t pixel, int depth) const {
        const Material& m = *s.m;
        const vec3 diffuse = fv(m.colour) * m.kd;
        vec3 u = diffuse * o.ambient;
        for (uint32_t li = 0; li < sc.light_count; ++li) {
            const PointLight& light = sc.lights[li];
            const vec3 lp = fv(light.position);
            const vec3 to = lp - s.p;
            const float dist = glm::length(to);
            const vec3 l = to * (1.0f / dist);
            const float ndl = glm::dot(s.ns, l);
            if (!(ndl > 0)) continue;
            float vis;
            if (o.area_samples > 0) {
                vis = area_visibility(s, to, dist, light_key(pixel, li, depth));
            } else {
                const vec3 so = offset_origin(s.p, s.ng, l, es.spawn_offset);
                vis = transmittance1(so, l, glm::length(lp - so));
            }
            u += omega(s, d, l, ndl, light) * vis;
        }
        return u;
    }

    uint32_t light_key(uint32_t pixel, uint32_t li, int depth) const {
        return mix32(o.seed * 0x632be5abU ^ mix32(pixel * 8u + uint32_t(depth)) ^ (li * 0x85ebca6bU));
    }

    static vec3 omega(const Surface& s, const vec3& d, const vec3& l, float ndl,
                      const PointLight& light) {
        const Material& m = *s.m;
        const vec3 refl = s.ns * (2 * ndl) - l;
        const float rv = std::fmax(glm::dot(refl, -d), 0.0f);
        const float spec = m.ks * std::pow(rv, m.shine);
        return fv(light.intensity) * (fv(m.colour) * m.kd * ndl + vec3(spec));
    }

    /// Reflection and refraction children of a hit (SPEC 2), traced one by one.
    vec3 children(const Surface& s, const vec3& d, int depth, float weight, uint32_t pixel) const {
        if (depth >= int(o.max_depth)) return vec3(0);
        const Material& m = *s.m;
        const bool transmitter = m.t > 0;
        if (!(m.ks > 0) && !transmitter) return vec3(0);
        vec3 u(0);
        const vec3 v = -d;
        const float cosi = glm::dot(s.ns, v);
        const float eta = s.entering ? 1 / m.ior : m.ior;
        const float k = 1 - eta * eta * (1 - cosi * cosi);
        const bool tir = transmitter && k < 0;
        if (tir) ++counts.tir_events;
        if (transmitter && !tir && weight * m.t > 0) {
            const vec3 td = glm::normalize(s.ns * (eta * cosi - std::sqrt(std::fmax(k, 0.0f))) - v * eta);
            ++counts.refract_rays;
            u += trace1(offset_origin(s.p, s.ng, td, es.spawn_offset), td, depth + 1,
                        weight * m.t, pixel);
        }
        const float w = weight * (tir ? m.ks + m.t : m.ks);
        if (w > 0) {
            const vec3 rd = glm::normalize(d - s.ns * (2 * glm::dot(s.ns, d)));
            ++counts.reflect_rays;
            u += trace1(offset_origin(s.p, s.ng, rd, es.spawn_offset), rd, depth + 1, w, pixel);
        }
        return u;
    }

    /// Weighted radiance of one ray (counted by the caller) and its subtree.
    vec3 trace1(const vec3& org, const vec3& d, int depth, float weight, uint32_t pixel) const {
        RTCIntersectContext cx;
        rtcInitIntersectContext(&cx);
        RTCRayHit rh;
        init_ray(&rh.ray, org, d, INFINITY, 0);
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(es.scene, &cx, &rh);
        if (depth == 1) ++counts.eye_rays;
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return fv(sc.background) * weight;
        if (depth == 1) ++counts.eye_hit_rays;
        const Surface s =
            surface(es, sc, org, d, rh.ray.tfar, rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v);
        return direct1(s, d, pixel, depth) * weight + children(s, d, depth, weight, pixel);
    }

    /// A 4x4 tile of eye rays as one packet; their shadow rays to each point light as one
    /// packet per light (area lights: 16 samples of one point per packet).
    void tile16(const CameraFrame& cam, uint32_t W, uint32_t tx, uint32_t ty, uint32_t y_end,
                float* rgb, uint32_t y0) const {
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        vec3 dirs[16];
        for (int k = 0; k < 16; ++k) {
            const uint32_t x = tx + uint32_t(k % 4), y = ty + uint32_t(k / 4);
            valid[k] = x < W && y < y_end ? -1 : 0;
            dirs[k] = cam.dir(float(x), float(y));
            rh.ray.org_x[k] = cam.from.x, rh.ray.org_y[k] = cam.from.y;
            rh.ray.org_z[k] = cam.from.z, rh.ray.tnear[k] = 0;
            rh.ray.dir_x[k] = dirs[k].x, rh.ray.dir_y[k] = dirs[k].y, rh.ray.dir_z[k] = dirs[k].z;
            rh.ray.time[k] = 0, rh.ray.tfar[k] = INFINITY, rh.ray.mask[k] = 0xFFFFFFFFu;
            rh.ray.id[k] = unsigned(k), rh.ray.flags[k] = 0;
            rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
            if (valid[k]) ++counts.eye_rays;
        }
        RTCIntersectContext icx;
        rtcInitIntersectContext(&icx);
        icx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        rtcIntersect16(valid, es.scene, &icx, &rh);
        Surface s[16];
        vec3 u[16];
        bool hit[16];
        for (int k = 0; k < 16; ++k) {
            hit[k] = valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
            if (!hit[k]) {
                u[k] = fv(sc.background);
                continue;
            }
            ++counts.eye_hit_rays;
            s[k] = surface(es, sc, cam.from, dirs[k], rh.ray.tfar[k], rh.hit.geomID[k],
                           rh.hit.primID[k], rh.hit.u[k], rh.hit.v[k]);
            u[k] = fv(s[k].m->colour) * s[k].m->kd * o.ambient;
        }
        alignas(64) RTCRay16 sr;
        alignas(64) int svalid[16];
        alignas(64) float trans[16];
        ShadowContext scx;
        rtcInitIntersectContext(&scx.base);
        scx.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        scx.transmittance = trans;
        for (uint32_t li = 0; li < sc.light_count; ++li) {
            const PointLight& light = sc.lights[li];
            const vec3 lp = fv(light.position);
            vec3 l[16], to[16];
            float ndl[16], dist[16];
            int lit = 0;
            for (int k = 0; k < 16; ++k) {
                svalid[k] = 0;
                if (!hit[k]) continue;
                to[k] = lp - s[k].p;
                dist[k] = glm::length(to[k]);
                l[k] = to[k] * (1.0f / dist[k]);
                ndl[k] = glm::dot(s[k].ns, l[k]);
                if (!(ndl[k] > 0)) continue;
                svalid[k] = -1;
                ++lit;
            }
            if (!lit) continue;
            float vis[16];
            if (o.area_samples > 0) {
                for (int k = 0; k < 16; ++k) {
                    if (!svalid[k]) continue;
                    const uint32_t x = tx + uint32_t(k % 4), y = ty + uint32_t(k / 4);
                    vis[k] = area_visibility(s[k], to[k], dist[k], light_key(y * W + x, li, 1));
                }
            } else {
                for (int k = 0; k < 16; ++k) {
                    trans[k] = 1;
                    const vec3 so = svalid[k] ? offset_origin(s[k].p, s[k].ng, l[k], es.spawn_offset)
                                              : cam.from;
                    const vec3 dir = svalid[k] ? l[k] : vec3(0, 0, 1);
                    sr.org_x[k] = so.x, sr.org_y[k] = so.y, sr.org_z[k] = so.z, sr.tnear[k] = 0;
                    sr.dir_x[k] = dir.x, sr.dir_y[k] = dir.y, sr.dir_z[k] = dir.z, sr.time[k] = 0;
                    sr.tfar[k] = svalid[k] ? glm::length(lp - so) : 0;
                    sr.mask[k] = 0xFFFFFFFFu, sr.id[k] = unsigned(k), sr.flags[k] = 0;
                }
                rtcOccluded16(svalid, es.scene, &scx.base, &sr);
                counts.shadow_rays += uint64_t(lit);
                for (int k = 0; k < 16; ++k)
                    if (svalid[k]) vis[k] = sr.tfar[k] < 0 ? 0.0f : trans[k];
            }
            for (int k = 0; k < 16; ++k)
                if (svalid[k]) u[k] += omega(s[k], dirs[k], l[k], ndl[k], light) * vis[k];
        }
        for (int k = 0; k < 16; ++k) {
            if (!valid[k]) continue;
            const uint32_t x = tx + uint32_t(k % 4), y = ty + uint32_t(k / 4);
            if (hit[k]) u[k] += children(s[k], dirs[k], 1, 1.0f, y * W + x);
            float* out = rgb + (size_t(y - y0) * W + x) * 3;
            out[0] = u[k].x, out[1] = u[k].y, out[2] = u[k].z;
        }
    }
};

}  // namespace

void EmbreeCounts::add(const EmbreeCounts& o) {
    eye_rays += o.eye_rays, eye_hit_rays += o.eye_hit_rays, reflect_rays += o.reflect_rays;
    refract_rays += o.refract_rays, tir_events += o.tir_events, shadow_rays += o.shadow_rays;
}

void embree_render(const EmbreeScene& es, const SceneDesc& sc, const EmbreeRenderOptions& o,
                   EmbreeFrame* out) {
    const uint32_t W = sc.camera.width, H = sc.camera.height;
    out->width = W, out->height = H;
    out->rgb.assign(size_t(W) * H * 3, 0.0f);
    out->counts = EmbreeCounts{};
    const int threads = o.threads < 1 ? 1 : o.threads;
    std::vector<EmbreeCounts> counts(static_cast<size_t>(threads));
    const CameraFrame cam = camera_frame(sc.camera);
    int strata = 0;
    while ((strata + 1) * (strata + 1) <= o.area_samples) ++strata;
    const auto t0 = std::chrono::steady_clock::now();
    // Chunks of 4 rows, as lmm's render job (one row of 4x4 tiles in packet mode).
    host::parallel_chunks(H, 4, threads, [&](uint32_t y0, uint32_t y1, int id) {
        // Embree's documented setting for its render threads: denormals flushed to zero.
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
        Tracer tr{es, sc, o, counts[size_t(id)], strata};
        float* rgb = out->rgb.data() + size_t(y0) * W * 3;
        if (o.mode == TraceMode::packet16) {
            for (uint32_t ty = y0; ty < y1; ty += 4)
                for (uint32_t tx = 0; tx < W; tx += 4) tr.tile16(cam, W, tx, ty, y1, rgb, y0);
            return;
        }
        for (uint32_t y = y0; y < y1; ++y)
            for (uint32_t x = 0; x < W; ++x) {
                const vec3 u = tr.trace1(cam.from, cam.dir(float(x), float(y)), 1, 1.0f, y * W + x);
                float* px = rgb + (size_t(y - y0) * W + x) * 3;
                px[0] = u.x, px[1] = u.y, px[2] = u.z;
            }
    });
    out->render_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    for (const EmbreeCounts& c : counts) out->counts.add(c);
}

}  // namespace lmm::peers
