// Uniform grid construction (cold code: once per scene). Two passes over the same cell walk:
// the size query counts the cell entries, the build counts them into cell_start, turns the
// counts into offsets and fills the items; no memory beyond the caller's block is used.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "diag.h"
#include "geom/grid_data.h"
#include "lmm/grid.h"

namespace lmm {
namespace detail {
namespace {

struct Bounds {
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    void add(const Float3& p) { add(p.x, p.y, p.z); }
    void add(double x, double y, double z) {
        const double v[3] = {x, y, z};
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
    }
};

/// Source primitive i of the scene in the order spheres, triangles, polygons, boxes: its
/// bounding box and, for planar primitives, its plane (unit normal n, offset d).
struct SourcePrim {
    uint32_t kind, index;
    Bounds box;
    bool planar = false;
    double n[3] = {0, 0, 0}, d = 0;
};

uint32_t prim_total(const SceneDesc& s) {
    return s.sphere_count + s.triangle_count + s.polygon_count + s.box_count;
}

void newell_normal(const Float3* v, uint32_t count, double n[3]) {
    n[0] = n[1] = n[2] = 0;
    for (uint32_t k = 0; k < count; ++k) {
        const Float3& a = v[k];
        const Float3& b = v[(k + 1) % count];
        n[0] += (double(a.y) - double(b.y)) * (double(a.z) + double(b.z));
        n[1] += (double(a.z) - double(b.z)) * (double(a.x) + double(b.x));
        n[2] += (double(a.x) - double(b.x)) * (double(a.y) + double(b.y));
    }
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int k = 0; k < 3; ++k) n[k] /= l;
}

SourcePrim source_prim(const SceneDesc& s, uint32_t i) {
    SourcePrim p;
    if (i < s.sphere_count) {
        const Sphere& q = s.spheres[i];
        p.kind = prim_sphere, p.index = i;
        p.box.add(double(q.centre.x) - double(q.radius), double(q.centre.y) - double(q.radius),
                  double(q.centre.z) - double(q.radius));
        p.box.add(double(q.centre.x) + double(q.radius), double(q.centre.y) + double(q.radius),
                  double(q.centre.z) + double(q.radius));
        return p;
    }
    i -= s.sphere_count;
    if (i < s.triangle_count) {
        const Triangle& q = s.triangles[i];
        p.kind = prim_triangle, p.index = i, p.planar = true;
        for (const Float3& v : q.v) p.box.add(v);
        newell_normal(q.v, 3, p.n);
        p.d = p.n[0] * double(q.v[0].x) + p.n[1] * double(q.v[0].y) + p.n[2] * double(q.v[0].z);
        return p;
    }
    i -= s.triangle_count;
    if (i < s.polygon_count) {
        const Polygon& q = s.polygons[i];
        const Float3* v = s.polygon_vertices + q.first;
        p.kind = prim_polygon, p.index = i, p.planar = true;
        for (uint32_t k = 0; k < q.count; ++k) p.box.add(v[k]);
        newell_normal(v, q.count, p.n);
        p.d = p.n[0] * double(v[0].x) + p.n[1] * double(v[0].y) + p.n[2] * double(v[0].z);
        return p;
    }
    i -= s.polygon_count;
    const Box& q = s.boxes[i];
    p.kind = prim_box, p.index = i;
    p.box.add(q.min);
    p.box.add(q.max);
    return p;
}

struct Layout {
    double bmin[3], cell[3], extent, diagonal;
    int32_t res[3];
    uint32_t prims, cells, smooth, poly_vertices;
    uint64_t items;  // cell entries of this resolution (count_items)
    size_t off_prims, off_start, off_items, off_poly2d, off_normals;
    size_t bytes_without_items;
};

size_t align_up(size_t x) {
    return (x + memory_alignment - 1) / memory_alignment * memory_alignment;
}

/// Cell index range [lo, hi] per axis of the cells primitive p's box (grown by the margin)
/// overlaps.
void cell_range(const Layout& L, const SourcePrim& p, int32_t lo[3], int32_t hi[3]) {
    const double margin = 1e-6 * L.extent;
    for (int k = 0; k < 3; ++k) {
        lo[k] = int32_t(std::floor((p.box.lo[k] - margin - L.bmin[k]) / L.cell[k]));
        hi[k] = int32_t(std::floor((p.box.hi[k] + margin - L.bmin[k]) / L.cell[k]));
        lo[k] = std::clamp(lo[k], 0, L.res[k] - 1);
        hi[k] = std::clamp(hi[k], 0, L.res[k] - 1);
    }
}

/// Whether primitive p (whose box overlaps cell c) is entered into cell c. The tests are
/// conservative by a margin of a millionth of the extent so that rounding in the traversal
/// never finds a primitive in a cell that does not list it.
bool touches(const Layout& L, const SourcePrim& p, const SceneDesc& s, const int32_t c[3]) {
    const double margin = 1e-6 * L.extent;
    double centre[3], half[3];
    for (int k = 0; k < 3; ++k) {
        half[k] = 0.5 * L.cell[k] + margin;
        centre[k] = L.bmin[k] + (c[k] + 0.5) * L.cell[k];
    }
    if (p.planar) {
        const double r = half[0] * std::fabs(p.n[0]) + half[1] * std::fabs(p.n[1]) +
                         half[2] * std::fabs(p.n[2]);
        const double dist = p.n[0] * centre[0] + p.n[1] * centre[1] + p.n[2] * centre[2] - p.d;
        return std::fabs(dist) <= r;
    }
    if (p.kind == prim_sphere) {
        const Sphere& q = s.spheres[p.index];
        const double cc[3] = {q.centre.x, q.centre.y, q.centre.z};
        double d2 = 0;
        for (int k = 0; k < 3; ++k) {
            const double e = std::max(0.0, std::fabs(cc[k] - centre[k]) - half[k]);
            d2 += e * e;
        }
        return d2 <= double(q.radius) * double(q.radius);
    }
    return true;
}

/// Calls f(cell index) for every cell primitive p touches.
template <class F>
void for_each_cell(const Layout& L, const SourcePrim& p, const SceneDesc& s, F&& f) {
    int32_t lo[3], hi[3];
    cell_range(L, p, lo, hi);
    for (int32_t z = lo[2]; z <= hi[2]; ++z)
        for (int32_t y = lo[1]; y <= hi[1]; ++y)
            for (int32_t x = lo[0]; x <= hi[0]; ++x) {
                const int32_t c[3] = {x, y, z};
                if (touches(L, p, s, c)) f(uint32_t((z * L.res[1] + y) * L.res[0] + x));
            }
}

uint64_t count_items(const Layout& L, const SceneDesc& s) {
    uint64_t n = 0;
    for (uint32_t i = 0; i < L.prims; ++i)
        for_each_cell(L, source_prim(s, i), s, [&](uint32_t) { ++n; });
    return n;
}

// ---- Resolution choice -------------------------------------------------------------------
//
// With GridParams::cells_per_primitive = k > 0 the resolution is the fixed heuristic: about
// k cells per primitive, shaped like the box (cell edge = cbrt(volume * ... / (k N))), each
// axis in [1, max_resolution]. With k = 0 (the default) the same formula is evaluated for
// k = 1/8, 1/4, ..., 64 (stopping before a resolution of more than auto_max_cells cells) and
// the resolution of lowest estimated cost per ray is taken (the search stops after two
// candidates in a row cost more than the best so far; the cost is about unimodal in k):
//
//   cost = C_step * S + C_list * Lbar + C_line * T,    p = A_cell / A_box
//   S    = cells * p      cells a random line through the box crosses (Cauchy-Crofton: a
//                         random line meeting the box meets a convex cell with probability
//                         area(cell) / area(box))
//   T    = entries * p    cell entries (primitive tests) such a line meets
//   Lbar = sum_c n_c^2 / entries, the list length of the cell of a random cell entry
//
// Random lines alone (S and T) describe a box full of rays, but a ray tracer's rays start on
// surfaces (secondary and shadow rays) and end on them (hits), so each ray tests the list of
// the cells it leaves and reaches. In "teapot in a stadium" scenes (demo/scenes/balls.nff:
// 7381 small spheres in a 1.3-unit sphereflake on a 24 x 24 floor) random lines nearly
// always miss the cluster (T is ~6 at k = 4) while every ray from the flake tests ~60 spheres;
// Lbar is that number. Lbar needs the list length of cells, which the size query has no
// memory for, so it is estimated from the auto_samples cell entries of smallest hash of
// (primitive, cell) (a deterministic uniform sample): one pass keeps the sampled cells, a
// second counts the primitives entered into each of them.
//
// Constants (relative to C_list = 1), per precision, since the f32 grid serves the SIMD path
// (16-lane packets, where a primitive test serves every lane of the packet that stands in the
// cell but a packet step costs mask bookkeeping and serves one cell) and the f64 grid the
// scalar reference path. Calibrated on the five demo scenes (RRTA, 512 x 512, one thread,
// thread CPU time at k = 1/8 ... 64; AVX-512, 16 lanes): the chosen k costs at most ~7 %
// over the best k of that sweep on each scene, for f32 balls k = 8 (best 16), tetra 1/8,
// gears 1/2 (best 1/8), fig1 and fig5 1/8; for f64 balls 32, fig1 1, fig5, gears, tetra 2.
// In the SIMD path a cell step costs about six list entries, in the scalar path about one.
// The old fixed k = 4 was up to 1.8x slower than the best k (balls, gears in SIMD).
// Re-checked after the 4x4 eye-ray tiles and the packet cull (a packet skips the entries of a
// cell whose boxes miss the box of its segments there, so a long list costs a packet less
// than its length): f32 C_step 6 -> 8. Sweep of k (RRTA, 512 x 512, one thread, render_ms
// medians; fig1 640 x 480): best f32 k is fig1, fig5 <= 1/2 (one cell), tetra 1/8, gears 1/8
// (1/4 is ~13 % slower, the 1/2 that C_step = 6 chose ~1.5x), balls 4 - 8 (equal). C_step = 8
// chooses fig1, fig5, tetra 1/8, gears 1/4 and balls 8; C_step 9 - 16 would take gears to 1/8
// but balls to 4, whose longest list (178) the grid_resolution test rules out.
struct CostModel {
    double step, list, line;
};
constexpr CostModel cost_f32 = {8.0, 1.0, 0.0};  // re-checked with the packet cull, see above
constexpr CostModel cost_f64 = {1.0, 1.0, 0.25};
constexpr uint32_t auto_max_cells = 1u << 22;  // 16 MiB of cell offsets at most
constexpr int auto_samples = 128;
constexpr int auto_k_min_log2 = -3, auto_k_max_log2 = 6;

/// The scene's box (flat axes widened to a slab) and extent.
struct SceneBox {
    double lo[3], size[3], extent, diagonal, volume;
};

SceneBox scene_box(const SceneDesc& s, uint32_t prims) {
    Bounds all;
    double maxabs = 0;
    for (uint32_t i = 0; i < prims; ++i) {
        const SourcePrim p = source_prim(s, i);
        for (int k = 0; k < 3; ++k) {
            all.lo[k] = std::min(all.lo[k], p.box.lo[k]);
            all.hi[k] = std::max(all.hi[k], p.box.hi[k]);
            maxabs = std::max({maxabs, std::fabs(p.box.lo[k]), std::fabs(p.box.hi[k])});
        }
    }
    SceneBox b{};
    double diag2 = 0;
    for (int k = 0; k < 3; ++k) b.size[k] = all.hi[k] - all.lo[k], diag2 += b.size[k] * b.size[k];
    b.diagonal = std::sqrt(diag2);
    b.extent = std::max(b.diagonal, maxabs);
    // Flat scenes (a single polygon) get a slab of a thousandth of the diagonal, so that the
    // cell size is never zero, and at least 8 float ulps of the largest coordinate, so that
    // the slab exists in float. Not of the extent: 1e4 from the origin that would widen every
    // axis below 10 units and move the light mesh lattice (its origin is the box minimum).
    const double min_size = std::max(1e-3 * b.diagonal, 1e-6 * b.extent);
    b.volume = 1;
    for (int k = 0; k < 3; ++k) {
        if (b.size[k] < min_size) {
            const double grow = 0.5 * (min_size - b.size[k]);
            all.lo[k] -= grow, all.hi[k] += grow, b.size[k] = min_size;
        }
        b.lo[k] = all.lo[k];
        b.volume *= b.size[k];
    }
    return b;
}

/// Resolution and cell size of about k cells per primitive, each axis in [1, max_resolution].
void set_resolution(Layout& L, const SceneBox& b, double k, uint32_t max_resolution) {
    const double edge = std::cbrt(b.volume / (k * double(L.prims)));
    L.cells = 1;
    for (int a = 0; a < 3; ++a) {
        const double r = std::ceil(b.size[a] / edge);
        L.res[a] = int32_t(std::clamp(r, 1.0, double(max_resolution)));
        L.bmin[a] = b.lo[a];
        L.cell[a] = b.size[a] / L.res[a];
        L.cells *= uint32_t(L.res[a]);
    }
}

uint64_t mix(uint64_t x) {  // splitmix64 finaliser
    x ^= x >> 30, x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27, x *= 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

/// Cell entries of L's resolution and the estimate of Lbar (see above).
void cell_stats(const Layout& L, const SceneDesc& s, uint64_t* items, double* lbar) {
    // Pass 1: the auto_samples entries of smallest key = hash << 32 | cell.
    uint64_t key[auto_samples];
    int m = 0, top = 0;  // samples kept, index of the largest key
    uint64_t n = 0;
    for (uint32_t i = 0; i < L.prims; ++i)
        for_each_cell(L, source_prim(s, i), s, [&](uint32_t c) {
            ++n;
            const uint64_t k = (mix((uint64_t(i) << 32) | c) & 0xffffffff00000000ull) | c;
            if (m < auto_samples) {
                key[m] = k;
                if (k > key[top]) top = m;
                ++m;
            } else if (k < key[top]) {
                key[top] = k;
                for (int j = 0; j < auto_samples; ++j)
                    if (key[j] > key[top]) top = j;
            }
        });
    *items = n;
    *lbar = 0;
    if (m == 0) return;
    // Pass 2: list length of each sampled cell. The samples sorted by cell index: those a
    // primitive's cell range may hold lie between the indices of its corners.
    std::sort(key, key + m, [](uint64_t a, uint64_t b) {
        return (a & 0xffffffffu) < (b & 0xffffffffu);
    });
    uint32_t cell[auto_samples], len[auto_samples] = {};
    for (int j = 0; j < m; ++j) cell[j] = uint32_t(key[j] & 0xffffffffu);
    const auto index = [&](int32_t x, int32_t y, int32_t z) {
        return uint32_t((z * L.res[1] + y) * L.res[0] + x);
    };
    for (uint32_t i = 0; i < L.prims; ++i) {
        const SourcePrim p = source_prim(s, i);
        int32_t lo[3], hi[3];
        cell_range(L, p, lo, hi);
        const uint32_t last = index(hi[0], hi[1], hi[2]);
        for (int j = int(std::lower_bound(cell, cell + m, index(lo[0], lo[1], lo[2])) - cell);
             j < m && cell[j] <= last; ++j) {
            const int32_t x = int32_t(cell[j] % uint32_t(L.res[0]));
            const int32_t y = int32_t(cell[j] / uint32_t(L.res[0]) % uint32_t(L.res[1]));
            const int32_t z = int32_t(cell[j] / uint32_t(L.res[0]) / uint32_t(L.res[1]));
            const int32_t c[3] = {x, y, z};
            if (x >= lo[0] && x <= hi[0] && y >= lo[1] && y <= hi[1] && touches(L, p, s, c))
                ++len[j];
        }
    }
    uint64_t sum = 0;
    for (int j = 0; j < m; ++j) sum += len[j];
    *lbar = double(sum) / m;
}

/// Resolution of least estimated cost (see above); L.items set.
void choose_resolution(Layout& L, const SceneBox& b, const SceneDesc& s, const GridParams& gp,
                       const CostModel& cm) {
    const double a_box = b.size[0] * b.size[1] + b.size[1] * b.size[2] + b.size[2] * b.size[0];
    Layout best = L;
    double best_cost = HUGE_VAL;
    int32_t prev[3] = {0, 0, 0};
    int worse = 0;  // candidates in a row costlier than the best
    for (int e = auto_k_min_log2; e <= auto_k_max_log2 && worse < 2; ++e) {
        Layout T = L;
        set_resolution(T, b, std::ldexp(1.0, e), gp.max_resolution);
        if (e > auto_k_min_log2 && T.cells > auto_max_cells) break;
        if (T.res[0] == prev[0] && T.res[1] == prev[1] && T.res[2] == prev[2]) continue;
        for (int a = 0; a < 3; ++a) prev[a] = T.res[a];
        double lbar = 0;
        cell_stats(T, s, &T.items, &lbar);
        const double a_cell = T.cell[0] * T.cell[1] + T.cell[1] * T.cell[2] +
                              T.cell[2] * T.cell[0];
        const double p = a_cell / a_box;
        const double cost = cm.step * double(T.cells) * p + cm.list * lbar +
                            cm.line * double(T.items) * p;
        if (cost < best_cost)
            best_cost = cost, best = T, worse = 0;
        else
            ++worse;
    }
    L = best;
}

template <class S>
Layout make_layout(const SceneDesc& s, const GridParams& gp) {
    Layout L{};
    L.prims = prim_total(s);
    const SceneBox b = scene_box(s, L.prims);
    L.extent = b.extent;
    L.diagonal = b.diagonal;
    if (gp.cells_per_primitive > 0) {
        set_resolution(L, b, double(gp.cells_per_primitive), gp.max_resolution);
        L.items = count_items(L, s);
    } else {
        choose_resolution(L, b, s, gp, sizeof(S) == sizeof(float) ? cost_f32 : cost_f64);
    }
    L.smooth = 0;
    for (uint32_t i = 0; i < s.triangle_count; ++i) L.smooth += s.triangles[i].has_normals ? 1 : 0;
    L.poly_vertices = s.polygon_vertex_count;
    size_t at = align_up(sizeof(GridData<S>));
    L.off_prims = at, at = align_up(at + sizeof(Prim<S>) * L.prims);
    L.off_poly2d = at, at = align_up(at + sizeof(S) * 2 * L.poly_vertices);
    L.off_normals = at, at = align_up(at + sizeof(Vec3<S>) * 3 * L.smooth);
    L.off_start = at, at = align_up(at + sizeof(uint32_t) * (size_t(L.cells) + 1));
    L.off_items = at;
    L.bytes_without_items = at;
    return L;
}

template <class S>
Vec3<S> v3(const Float3& f) {
    return {S(f.x), S(f.y), S(f.z)};
}
template <class S>
Vec3<S> v3(double x, double y, double z) {
    return {S(x), S(y), S(z)};
}

template <class S>
Prim<S> prepare(const SceneDesc& s, const SourcePrim& sp, S* poly2d, uint32_t& poly_at,
                Vec3<S>* normals, uint32_t& smooth_at) {
    Prim<S> p{};
    p.kind = sp.kind;
    p.source_index = sp.index;
    p.first = no_normals;
    switch (sp.kind) {
        case prim_sphere: {
            const Sphere& q = s.spheres[sp.index];
            p.a = v3<S>(q.centre);
            p.b = v3<S>(q.radius, double(q.radius) * double(q.radius), 0);
            p.material = q.material;
            break;
        }
        case prim_triangle: {
            const Triangle& q = s.triangles[sp.index];
            p.a = v3<S>(q.v[0]);
            p.b = v3<S>(double(q.v[1].x) - double(q.v[0].x), double(q.v[1].y) - double(q.v[0].y),
                        double(q.v[1].z) - double(q.v[0].z));
            p.c = v3<S>(double(q.v[2].x) - double(q.v[0].x), double(q.v[2].y) - double(q.v[0].y),
                        double(q.v[2].z) - double(q.v[0].z));
            p.material = q.material;
            if (q.has_normals) {
                p.first = smooth_at;
                for (int k = 0; k < 3; ++k) {
                    const Float3& n = q.normals[k];
                    const double l = std::sqrt(double(n.x) * double(n.x) + double(n.y) * double(n.y) +
                                               double(n.z) * double(n.z));
                    normals[3 * smooth_at + k] = l > 0 ? v3<S>(double(n.x) / l, double(n.y) / l, double(n.z) / l)
                                                       : v3<S>(sp.n[0], sp.n[1], sp.n[2]);
                }
                ++smooth_at;
            }
            break;
        }
        case prim_polygon: {
            const Polygon& q = s.polygons[sp.index];
            p.a = v3<S>(sp.n[0], sp.n[1], sp.n[2]);
            int dom = 0;
            for (int k = 1; k < 3; ++k)
                if (std::fabs(sp.n[k]) > std::fabs(sp.n[dom])) dom = k;
            const int u = dom == 0 ? 1 : 0, v = dom == 2 ? 1 : 2;
            p.b = v3<S>(sp.d, u, v);
            p.first = poly_at;
            p.count = q.count;
            double umin = HUGE_VAL, umax = -HUGE_VAL, vmin = HUGE_VAL, vmax = -HUGE_VAL;
            for (uint32_t k = 0; k < q.count; ++k) {
                const Float3& w = s.polygon_vertices[q.first + k];
                const double c[3] = {w.x, w.y, w.z};
                poly2d[2 * (poly_at + k)] = S(c[u]);
                poly2d[2 * (poly_at + k) + 1] = S(c[v]);
                umin = std::min(umin, c[u]), umax = std::max(umax, c[u]);
                vmin = std::min(vmin, c[v]), vmax = std::max(vmax, c[v]);
            }
            p.c = v3<S>(umin, umax, vmin);
            p.c2 = S(vmax);
            poly_at += q.count;
            p.material = q.material;
            break;
        }
        default: {
            const Box& q = s.boxes[sp.index];
            p.a = v3<S>(q.min);
            p.b = v3<S>(q.max);
            p.material = q.material;
        }
    }
    p.transmit = S(s.materials[p.material].t);
    p.lo = v3<S>(sp.box.lo[0], sp.box.lo[1], sp.box.lo[2]);
    p.hi = v3<S>(sp.box.hi[0], sp.box.hi[1], sp.box.hi[2]);
    return p;
}

template <class S>
Status build(const SceneDesc& s, const GridParams& gp, void* mem, size_t bytes, Grid* out,
             Diagnostic* diag) {
    const Layout L = make_layout<S>(s, gp);
    const uint64_t items = L.items;
    if (items >= 0xffffffffull)
        return fail(diag, Status::out_of_range, "grid: %llu cell entries exceed 32 bits",
                    static_cast<unsigned long long>(items));
    const size_t need = L.bytes_without_items + sizeof(uint32_t) * size_t(items);
    if (!mem || bytes < need) return too_small(diag, "grid memory", need, bytes);
    if (reinterpret_cast<uintptr_t>(mem) % memory_alignment)
        return fail(diag, Status::misaligned, "grid memory: not aligned to %u bytes",
                    unsigned(memory_alignment));
    char* base = static_cast<char*>(mem);
    auto* g = reinterpret_cast<GridData<S>*>(base);
    auto* prims = reinterpret_cast<Prim<S>*>(base + L.off_prims);
    auto* poly2d = reinterpret_cast<S*>(base + L.off_poly2d);
    auto* normals = reinterpret_cast<Vec3<S>*>(base + L.off_normals);
    auto* start = reinterpret_cast<uint32_t*>(base + L.off_start);
    auto* item = reinterpret_cast<uint32_t*>(base + L.off_items);

    uint32_t poly_at = 0, smooth_at = 0;
    std::memset(start, 0, sizeof(uint32_t) * (size_t(L.cells) + 1));
    for (uint32_t i = 0; i < L.prims; ++i) {
        const SourcePrim sp = source_prim(s, i);
        prims[i] = prepare<S>(s, sp, poly2d, poly_at, normals, smooth_at);
        for_each_cell(L, sp, s, [&](uint32_t c) { ++start[c + 1]; });
    }
    for (uint32_t c = 0; c < L.cells; ++c) start[c + 1] += start[c];
    // Fill with start[c] as the cursor of cell c; afterwards start[c] = old start[c + 1], so
    // one shift restores the offsets.
    for (uint32_t i = 0; i < L.prims; ++i)
        for_each_cell(L, source_prim(s, i), s, [&](uint32_t c) { item[start[c]++] = i; });
    for (uint32_t c = L.cells; c > 0; --c) start[c] = start[c - 1];
    start[0] = 0;

    g->bmin = v3<S>(L.bmin[0], L.bmin[1], L.bmin[2]);
    g->cell = v3<S>(L.cell[0], L.cell[1], L.cell[2]);
    g->inv_cell = v3<S>(1.0 / L.cell[0], 1.0 / L.cell[1], 1.0 / L.cell[2]);
    g->bmax = v3<S>(L.bmin[0] + L.res[0] * L.cell[0], L.bmin[1] + L.res[1] * L.cell[1],
                    L.bmin[2] + L.res[2] * L.cell[2]);
    for (int k = 0; k < 3; ++k) g->res[k] = L.res[k];
    g->prim_count = L.prims;
    g->extent = S(L.extent);
    g->spawn_offset = S(spawn_offset_for(L.diagonal, L.extent));
    g->cell_start = start;
    g->items = item;
    g->prims = prims;
    g->poly2d = poly2d;
    g->normals = normals;

    Grid r;
    r.data = g;
    r.precision = sizeof(S) == sizeof(double) ? Precision::f64 : Precision::f32;
    for (int k = 0; k < 3; ++k) r.resolution[k] = uint32_t(L.res[k]);
    r.primitive_count = L.prims;
    r.item_count = uint32_t(items);
    r.bytes = need;
    r.bounds_min = {float(L.bmin[0]), float(L.bmin[1]), float(L.bmin[2])};
    r.bounds_max = {float(g->bmax.x), float(g->bmax.y), float(g->bmax.z)};
    *out = r;
    return Status::ok;
}

Status check_params(const GridParams& gp, Diagnostic* diag) {
    if (!(gp.cells_per_primitive >= 0 && gp.cells_per_primitive <= 1024))
        return fail(diag, Status::invalid_argument,
                    "grid: cells_per_primitive %g not 0 (automatic) or in (0, 1024]",
                    double(gp.cells_per_primitive));
    if (gp.max_resolution < 1 || gp.max_resolution > 1024)
        return fail(diag, Status::invalid_argument, "grid: max_resolution %u not in 1..1024",
                    gp.max_resolution);
    if (gp.precision != Precision::f64 && gp.precision != Precision::f32)
        return fail(diag, Status::invalid_argument, "grid: unknown precision");
    return Status::ok;
}

}  // namespace
}  // namespace detail

Status grid_required_bytes(const SceneDesc& s, const GridParams& gp, size_t* bytes,
                           Diagnostic* diag) {
    using namespace detail;
    if (!bytes) return fail(diag, Status::invalid_argument, "grid_required_bytes: bytes is null");
    if (Status st = scene_validate(s, diag); st != Status::ok) return st;
    if (Status st = check_params(gp, diag); st != Status::ok) return st;
    const Layout L = gp.precision == Precision::f64 ? make_layout<double>(s, gp)
                                                    : make_layout<float>(s, gp);
    *bytes = L.bytes_without_items + sizeof(uint32_t) * size_t(L.items);
    return Status::ok;
}

Status grid_build(const SceneDesc& s, const GridParams& gp, void* mem, size_t bytes, Grid* out,
                  Diagnostic* diag) {
    using namespace detail;
    if (!out) return fail(diag, Status::invalid_argument, "grid_build: out is null");
    if (Status st = scene_validate(s, diag); st != Status::ok) return st;
    if (Status st = check_params(gp, diag); st != Status::ok) return st;
    return gp.precision == Precision::f64 ? build<double>(s, gp, mem, bytes, out, diag)
                                          : build<float>(s, gp, mem, bytes, out, diag);
}

}  // namespace lmm
