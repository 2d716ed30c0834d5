// The light mesh's layout in memory, and node lookup (see lmm/light_mesh.h for the design).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "geom/sealed_solids.h"
#include "geom/vec3.h"
#include "num/atomic.h"

namespace lmm::detail {

/// States of a brick's node certificates (kernels/node_certificates.h).
enum : uint32_t { cert_empty = 0, cert_busy = 1, cert_done = 2 };

/// Brick coordinates of dense brick index d (x fastest, then y, then z) in a lattice of
/// bdims bricks.
inline void dense_brick_xyz(uint64_t d, const int32_t bdims[3], int32_t* bi, int32_t* bj,
                            int32_t* bk) {
    const uint64_t nx = uint64_t(bdims[0]), ny = uint64_t(bdims[1]);
    *bi = int32_t(d % nx);
    *bj = int32_t((d / nx) % ny);
    *bk = int32_t(d / (nx * ny));
}

/// Index of the k-th set bit (from 0) of bits[0 .. words), given rank[w], the set bits before
/// word w: a binary search of the rank table for the last word whose rank is at most k, then
/// a select within the word. k must be below the bits' count.
inline uint64_t select_set_bit(const uint64_t* bits, const uint32_t* rank, uint64_t words,
                               uint64_t k) {
    uint64_t lo = 0, hi = words;
    while (hi - lo > 1) {
        const uint64_t mid = (lo + hi) / 2;
        if (rank[mid] <= k) lo = mid;
        else hi = mid;
    }
    uint64_t word = bits[lo];
    for (uint64_t skip = k - rank[lo]; skip; --skip) word &= word - 1;
    return lo * 64 + uint64_t(__builtin_ctzll(word));
}

template <class S>
struct LightMeshData {
    Vec3<S> origin;  // node (0,0,0): bounding box minimum minus r
    S h, inv_h, r, r2, eps;
    int32_t dims[3], bdims[3];
    bool box_implied;  // lattice_step_implies_boxes, fixed by the lattice (set by init)
    uint32_t lights, bricks;
    const uint64_t* brick_bits;   // dense, one bit per brick
    const uint32_t* brick_rank;   // used bricks before each 64-bit word of brick_bits
    const uint64_t* node_mask;    // per used brick: which of its 64 nodes are stored
    const uint32_t* node_first;   // per used brick: index of its first stored node
    uint64_t* class_a;            // per used brick: the stored nodes of class A (see below)
    // Per used brick, a class word: its nodes fall into class A (the bytes of its first stored
    // node) and class B (all others). Bits 0-11: box of A, bits 12-23: box of B (each lo i, j,
    // k then hi i, j, k within the brick, 2 bits apiece); bits 24-29: stored index of B's first
    // node; bit 30: every B node has the same bytes; bit 31: B is empty.
    uint32_t* brick_class;
    uint8_t* q;                   // lights bytes per stored node
    // Node certificates (kernels/node_certificates.h), filled while rendering: per used
    // brick a 2-bit state (cert_empty, cert_busy, cert_done; 16 to a word), per
    // stored node a bit (32 to a word). Shared by the render threads: atomic words.
    uint32_t* cert_state;
    uint32_t* cert_bits;
    SealedSolids<S> sealed;  // the solids whose inside nodes are not stored (sealed_solids.h)

    /// Empties the certificate state of used brick ub (its bytes changed).
    void forget_certificates(uint32_t ub) const {
        atomic::fetch_and(&cert_state[ub >> 4], ~(uint32_t(3) << (2 * (ub & 15))));
    }

    /// Brick coordinates of used brick ub: the ub-th set bit of brick_bits.
    void brick_xyz(uint32_t ub, int32_t* bi, int32_t* bj, int32_t* bk) const {
        const uint64_t words =
            (uint64_t(bdims[0]) * uint64_t(bdims[1]) * uint64_t(bdims[2]) + 63) / 64;
        dense_brick_xyz(select_set_bit(brick_bits, brick_rank, words, ub), bdims, bi, bj, bk);
    }

    /// Brick coordinates b[3] of used brick ub advanced to those of used brick ub + 1: the next
    /// set bit of brick_bits (storage order).
    void next_brick_xyz(int32_t b[3]) const {
        uint64_t d = (uint64_t(b[2]) * uint64_t(bdims[1]) + uint64_t(b[1])) * uint64_t(bdims[0]) +
                     uint64_t(b[0]) + 1;
        uint64_t word = brick_bits[d >> 6] & (~uint64_t(0) << (d & 63));
        while (!word) word = brick_bits[(d = (d | 63) + 1) >> 6];
        dense_brick_xyz((d & ~uint64_t(63)) + uint64_t(__builtin_ctzll(word)), bdims, &b[0],
                        &b[1], &b[2]);
    }

    /// Index of the used brick (bi, bj, bk), or -1. Inputs are within bdims.
    int64_t find_brick(int32_t bi, int32_t bj, int32_t bk) const {
        const uint32_t b = uint32_t((bk * bdims[1] + bj) * bdims[0] + bi);
        const uint64_t word = brick_bits[b >> 6];
        const uint64_t bit = uint64_t(1) << (b & 63);
        if (!(word & bit)) return -1;
        return int64_t(brick_rank[b >> 6]) + __builtin_popcountll(word & (bit - 1));
    }

    /// Index of the stored node (i, j, k), or -1; its used brick into *brick when given.
    /// Inputs are within dims.
    int64_t find(int32_t i, int32_t j, int32_t k, uint32_t* brick = nullptr) const {
        const int64_t found = find_brick(i >> 2, j >> 2, k >> 2);
        if (found < 0) return -1;
        const uint32_t ub = uint32_t(found);
        if (brick) *brick = ub;
        const uint32_t nb = uint32_t((((k & 3) * 4) + (j & 3)) * 4 + (i & 3));
        const uint64_t m = node_mask[ub];
        const uint64_t nbit = uint64_t(1) << nb;
        if (!(m & nbit)) return -1;
        return int64_t(node_first[ub]) + __builtin_popcountll(m & (nbit - 1));
    }
    Vec3<S> node(int32_t i, int32_t j, int32_t k) const {
        return {origin.x + h * S(i), origin.y + h * S(j), origin.z + h * S(k)};
    }
};

template <class S>
inline const LightMeshData<S>& light_mesh_data(const void* p) {
    return *static_cast<const LightMeshData<S>*>(p);
}

/// q = floor(255 v + 0.5), round half up. v is a product of float T values and carries their
/// rounding error (about 1e-7 relative); the 2^-12 added makes the ties that exact decimal
/// coefficients give (T = 0.7: 255 T = 178.5) round up in every path, as SPEC requires.
template <class Real>
inline Real quantize_visibility(const Real& v) {
    return num::floor(v * num::constant<Real>(255.0) + num::constant<Real>(0.5 + 1.0 / 4096));
}

/// q / 255 for every byte q, as the division gives it (a table: the division is slow and a
/// product with 1 / 255 rounds differently).
template <class S>
struct ByteVisibility {
    S v[256];
    constexpr ByteVisibility() : v{} {
        for (int q = 0; q < 256; ++q) v[q] = S(q) / S(255);
    }
};
template <class S>
inline constexpr ByteVisibility<S> byte_visibility_table{};
template <class S>
inline S byte_visibility(uint8_t q) { return byte_visibility_table<S>.v[q]; }

/// q as a number, from a table: summing loops then add a loaded number, with no conversion.
template <class S>
struct ByteValue {
    S v[256];
    constexpr ByteValue() : v{} {
        for (int q = 0; q < 256; ++q) v[q] = S(q);
    }
};
template <class S>
inline constexpr ByteValue<S> byte_value_table{};
template <class S>
inline S byte_value(uint8_t q) { return byte_value_table<S>.v[q]; }

/// Whether the lattice step is large against the rounding of its coordinates: h above 0.01 of
/// the largest coordinate plus 0.01 r (kernels/light_mesh.h, candidate_box_implied, says what
/// it implies). Depends on the lattice alone; init stores it in box_implied.
template <class S>
inline bool lattice_step_implies_boxes(const LightMeshData<S>& lm) {
    S mag = S(0);
    for (int a = 0; a < 3; ++a)
        mag = std::max(mag, std::max(std::fabs(lm.origin[a]),
                                     std::fabs(lm.origin[a] + lm.h * S(lm.dims[a] - 1))));
    return lm.h > S(0.01) * mag + S(0.01) * lm.r;
}

/// Whether the bytes of two nodes are equal: 8 and 4 lights at a time as words (no library
/// call, few branches; the fixed-size copies compile to single loads).
inline bool same_bytes(const uint8_t* a, const uint8_t* b, uint32_t lights) {
    uint32_t i = 0;
    for (; i + 8 <= lights; i += 8) {
        uint64_t x, y;
        std::memcpy(&x, a + i, 8), std::memcpy(&y, b + i, 8);
        if (x != y) return false;
    }
    if (i + 4 <= lights) {
        uint32_t x, y;
        std::memcpy(&x, a + i, 4), std::memcpy(&y, b + i, 4);
        if (x != y) return false;
        i += 4;
    }
    for (; i < lights; ++i)
        if (a[i] != b[i]) return false;
    return true;
}

/// Whether two nodes' bytes are equal on the lights of `lights_mask` (bit li: light li); with
/// every light's bit set, or more than 32 lights, on all of them (same_bytes).
inline bool same_bytes_on(const uint8_t* a, const uint8_t* b, uint32_t lights,
                          uint32_t lights_mask) {
    if (lights > 32 || lights_mask == (lights == 32 ? ~0u : (1u << lights) - 1u))
        return same_bytes(a, b, lights);
    for (uint32_t m = lights_mask; m; m &= m - 1)
        if (a[__builtin_ctz(m)] != b[__builtin_ctz(m)]) return false;
    return true;
}

}  // namespace lmm::detail
