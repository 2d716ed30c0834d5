// xsimd batch members of the number vocabulary. Absent when xsimd has no architecture for the
// target (XSIMD_NO_SUPPORTED_ARCHITECTURE): such ports instantiate the kernels on `float`.
#pragma once
#include <xsimd/xsimd.hpp>

#include <cstdint>
#include <type_traits>
#if defined(__SSE__)
#include <immintrin.h>
#endif

#include "num/scalar.h"

#ifndef XSIMD_NO_SUPPORTED_ARCHITECTURE
namespace lmm::detail::num {

template <class A>
struct Traits<xsimd::batch<float, A>> {
    using Scalar = float;
    using Mask = xsimd::batch_bool<float, A>;
    static constexpr int lanes = static_cast<int>(xsimd::batch<float, A>::size);
    static xsimd::batch<float, A> load(const float* p) {
        return xsimd::batch<float, A>::load_unaligned(p);
    }
};

template <class A>
inline xsimd::batch<float, A> select(const xsimd::batch_bool<float, A>& m,
                                     const xsimd::batch<float, A>& a,
                                     const xsimd::batch<float, A>& b) {
    return xsimd::select(m, a, b);
}
template <class A>
inline bool any(const xsimd::batch_bool<float, A>& m) { return xsimd::any(m); }
template <class A>
inline bool all(const xsimd::batch_bool<float, A>& m) { return xsimd::all(m); }
template <class A>
inline bool none(const xsimd::batch_bool<float, A>& m) { return xsimd::none(m); }

/// Exclusive or of two masks. xsimd 8.1's batch_bool operator^ computes an or on AVX-512
/// (mmask registers), so the kernels say mask_xor and this spells it as !=.
template <class A>
inline xsimd::batch_bool<float, A> mask_xor(const xsimd::batch_bool<float, A>& a,
                                            const xsimd::batch_bool<float, A>& b) {
    return a != b;
}

/// The mask of lanes whose bit is set (lane 0: bit 0): the bits themselves on AVX-512 (a mask
/// register); elsewhere lane k tests whether floor(bits / 2^k) is odd, in floats (exact for
/// the at most 16 bits of a float packet).
template <class Real>
inline std::enable_if_t<(Traits<Real>::lanes > 1), typename Traits<Real>::Mask> mask_from_bits(
    uint32_t bits) {
    using Mask = typename Traits<Real>::Mask;
    if constexpr (std::is_base_of<xsimd::avx512f, typename Real::arch_type>::value) {
        return Mask(static_cast<typename Mask::register_type>(bits));
    } else {
        static_assert(Traits<Real>::lanes <= 16, "lane bits beyond 2^16");
        alignas(64) static constexpr float inv_pow2[16] = {
            0x1p0f,  0x1p-1f,  0x1p-2f,  0x1p-3f,  0x1p-4f,  0x1p-5f,  0x1p-6f,  0x1p-7f,
            0x1p-8f, 0x1p-9f, 0x1p-10f, 0x1p-11f, 0x1p-12f, 0x1p-13f, 0x1p-14f, 0x1p-15f};
        const Real scaled = Real(static_cast<float>(bits)) * Real::load_aligned(inv_pow2);
        const Real t = xsimd::floor(scaled);
        return t != xsimd::floor(t * Real(0.5f)) * Real(2.0f);
    }
}

/// Lane bits of a mask, lane 0 in bit 0 (at most 16 lanes of float on AVX-512). Where the
/// mask register is a bit mask (AVX-512) or has a movemask instruction (SSE, AVX) it is read
/// directly; elsewhere through memory.
template <class A>
inline uint32_t bits(const xsimd::batch_bool<float, A>& m) {
    using Reg = typename xsimd::batch_bool<float, A>::register_type;
    constexpr int n = static_cast<int>(xsimd::batch_bool<float, A>::size);
    // Asked of the architecture, not of Reg: a vector register type as a template argument
    // (std::is_integral<__m256>) drops its attributes, which GCC warns about.
    if constexpr (std::is_base_of<xsimd::avx512f, A>::value) {
        return static_cast<uint32_t>(static_cast<Reg>(m));
#if defined(__AVX__)
    } else if constexpr (sizeof(Reg) == 32) {
        return static_cast<uint32_t>(_mm256_movemask_ps(m));
#endif
#if defined(__SSE__)
    } else if constexpr (sizeof(Reg) == 16) {
        return static_cast<uint32_t>(_mm_movemask_ps(m));
#endif
    } else {
        alignas(64) bool b[n];
        m.store_aligned(b);
        uint32_t r = 0;
        for (int i = 0; i < n; ++i) r |= static_cast<uint32_t>(b[i]) << i;
        return r;
    }
}

template <class A>
inline xsimd::batch<float, A> sqrt(const xsimd::batch<float, A>& x) { return xsimd::sqrt(x); }
template <class A>
inline xsimd::batch<float, A> abs(const xsimd::batch<float, A>& x) { return xsimd::abs(x); }
template <class A>
inline xsimd::batch<float, A> floor(const xsimd::batch<float, A>& x) { return xsimd::floor(x); }
template <class A>
inline xsimd::batch<float, A> ceil(const xsimd::batch<float, A>& x) { return xsimd::ceil(x); }
template <class A>
inline xsimd::batch<float, A> pow(const xsimd::batch<float, A>& x,
                                  const xsimd::batch<float, A>& y) {
    return xsimd::pow(x, y);
}
template <class A>
inline void sin_cos(const xsimd::batch<float, A>& x, xsimd::batch<float, A>* s,
                    xsimd::batch<float, A>* c) {
    const auto sc = xsimd::sincos(x);
    *s = sc.first, *c = sc.second;
}
template <class A>
inline xsimd::batch<float, A> min(const xsimd::batch<float, A>& a,
                                  const xsimd::batch<float, A>& b) {
    return xsimd::min(a, b);
}
template <class A>
inline xsimd::batch<float, A> max(const xsimd::batch<float, A>& a,
                                  const xsimd::batch<float, A>& b) {
    return xsimd::max(a, b);
}
/// Smallest and largest lane (AVX-512 by its reduction sequences, elsewhere through memory).
template <bool Largest, class A>
inline float reduce_extreme(const xsimd::batch<float, A>& x) {
    constexpr int n = static_cast<int>(xsimd::batch<float, A>::size);
#if defined(__AVX512F__)
    if constexpr (sizeof(typename xsimd::batch<float, A>::register_type) == 64) {
        return Largest ? _mm512_reduce_max_ps(x) : _mm512_reduce_min_ps(x);
    } else
#endif
    {
        alignas(64) float b[n];
        x.store_aligned(b);
        float r = b[0];
        for (int i = 1; i < n; ++i) r = (Largest ? b[i] > r : b[i] < r) ? b[i] : r;
        return r;
    }
}
template <class A>
inline float reduce_min(const xsimd::batch<float, A>& x) {
    return reduce_extreme<false>(x);
}
template <class A>
inline float reduce_max(const xsimd::batch<float, A>& x) {
    return reduce_extreme<true>(x);
}
template <class A>
inline float lane(const xsimd::batch<float, A>& x, int i) {
    return x.get(static_cast<std::size_t>(i));
}
template <class A>
inline void store(const xsimd::batch<float, A>& x, float* out) {
    x.store_unaligned(out);
}

/// Stores whole numbers in [0, 255] as bytes, lane k to out[k]: converted and narrowed in
/// the registers on AVX-512, elsewhere through 32-bit integers.
template <class A>
inline void store_bytes(const xsimd::batch<float, A>& x, uint8_t* out) {
    if constexpr (std::is_base_of<xsimd::avx512f, A>::value) {
#if defined(__AVX512F__)
        _mm_storeu_si128(reinterpret_cast<__m128i*>(out),
                         _mm512_cvtepi32_epi8(_mm512_cvttps_epi32(x)));
        return;
#endif
    }
    constexpr std::size_t n = xsimd::batch<float, A>::size;
    alignas(64) int32_t t[n];
    xsimd::batch_cast<int32_t>(x).store_aligned(t);
    for (std::size_t k = 0; k < n; ++k) out[k] = static_cast<uint8_t>(t[k]);
}

}  // namespace lmm::detail::num
#endif
