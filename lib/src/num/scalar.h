// Scalar members of the number vocabulary: a packet of one lane. Masks are plain bools.
#pragma once
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "num/traits.h"

namespace lmm::detail::num {

template <>
struct Traits<double> {
    using Scalar = double;
    using Mask = bool;
    static constexpr int lanes = 1;
    static double load(const double* p) { return *p; }
};
template <>
struct Traits<float> {
    using Scalar = float;
    using Mask = bool;
    static constexpr int lanes = 1;
    static float load(const float* p) { return *p; }
};

template <class S>
inline S select(bool m, S a, S b) {
    return m ? a : b;
}
inline bool any(bool m) { return m; }
inline bool all(bool m) { return m; }
inline bool none(bool m) { return !m; }
inline uint32_t bits(bool m) { return m ? 1u : 0u; }
inline bool mask_xor(bool a, bool b) { return a != b; }

/// The mask of lanes whose bit is set (scalar: bit 0).
template <class Real>
inline std::enable_if_t<Traits<Real>::lanes == 1, bool> mask_from_bits(uint32_t bits) {
    return (bits & 1u) != 0;
}

inline double sqrt(double x) { return std::sqrt(x); }
inline float sqrt(float x) { return std::sqrt(x); }
inline double abs(double x) { return std::fabs(x); }
inline float abs(float x) { return std::fabs(x); }
inline double floor(double x) { return std::floor(x); }
inline float floor(float x) { return std::floor(x); }
inline double ceil(double x) { return std::ceil(x); }
inline float ceil(float x) { return std::ceil(x); }
inline double pow(double x, double y) { return std::pow(x, y); }
inline float pow(float x, float y) { return std::pow(x, y); }
/// Sine and cosine of x (radians) at once.
inline void sin_cos(double x, double* s, double* c) { *s = std::sin(x), *c = std::cos(x); }
inline void sin_cos(float x, float* s, float* c) { *s = std::sin(x), *c = std::cos(x); }
inline double min(double a, double b) { return a < b ? a : b; }
inline float min(float a, float b) { return a < b ? a : b; }
inline double max(double a, double b) { return a > b ? a : b; }
inline float max(float a, float b) { return a > b ? a : b; }

/// Smallest and largest lane of a packet (scalar: the value itself).
inline double reduce_min(double x) { return x; }
inline float reduce_min(float x) { return x; }
inline double reduce_max(double x) { return x; }
inline float reduce_max(float x) { return x; }

/// Lane i of a packet, and the packet from lanes (scalar: the value itself).
template <class S>
inline S lane(S x, int) {
    return x;
}
template <class S>
inline void store(S x, S* out) {
    *out = x;
}
/// A whole number in [0, 255] as a byte.
template <class S>
inline void store_bytes(S x, uint8_t* out) {
    *out = static_cast<uint8_t>(x);
}

}  // namespace lmm::detail::num
