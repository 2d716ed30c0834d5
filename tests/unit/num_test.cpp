// The number vocabulary on every lane: masks combine lane by lane on each path.
#include <gtest/gtest.h>

#include "num/batch.h"
#include "port.h"

namespace {
using namespace lmm::detail;

template <class Real>
uint32_t lanes_above(float threshold) {
    alignas(64) float v[64];
    for (int i = 0; i < num::lanes<Real>; ++i) v[i] = float(i);
    return num::bits(num::load<Real>(v) > Real(threshold));
}

TEST(NumMask, XorIsExclusiveOnEveryLane) {
    // xsimd 8.1 turns batch_bool ^ into an or on AVX-512; mask_xor must not.
    using R = lmm::port::Real;
    alignas(64) float v[64];
    for (int i = 0; i < num::lanes<R>; ++i) v[i] = float(i);
    const R x = num::load<R>(v);
    const float lo = float(num::lanes<R>) / 4, hi = float(num::lanes<R>) / 2;
    const uint32_t a = lanes_above<R>(lo), b = lanes_above<R>(hi);
    EXPECT_EQ(num::bits(num::mask_xor(x > R(lo), x > R(hi))), a ^ b);
    EXPECT_EQ(num::bits(num::mask_xor(x > R(lo), x > R(lo))), 0u);
    EXPECT_EQ(num::mask_xor(true, false), true);
    EXPECT_EQ(num::mask_xor(true, true), false);
}

template <class Real>
void expect_mask_from_bits_round_trip() {
    constexpr int L = num::lanes<Real>;
    for (uint32_t bits = 0; bits < (1u << L); ++bits)
        ASSERT_EQ(num::bits(num::mask_from_bits<Real>(bits)), bits) << "lanes " << L;
}

TEST(NumMask, FromBitsRoundTripsEveryPattern) {
    expect_mask_from_bits_round_trip<lmm::port::Real>();
    // The generic (float) form on the narrower x86 packets the compiler can target too.
#if defined(__SSE2__)
    expect_mask_from_bits_round_trip<xsimd::batch<float, xsimd::sse2>>();
#endif
#if defined(__AVX2__) && defined(__FMA__)
    expect_mask_from_bits_round_trip<xsimd::batch<float, xsimd::fma3<xsimd::avx2>>>();
#endif
}

}  // namespace
