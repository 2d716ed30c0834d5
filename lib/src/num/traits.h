// Number vocabulary shared by every path. Kernels are templates on `Real`, which is a scalar
// (`double` for the reference path, `float` where xsimd has no architecture) or an xsimd batch;
// they use only the names declared here and in scalar.h / batch.h, so one algorithm text serves
// every path. A fixed-point type will add its own specialisation of Traits and the same names.
#pragma once
#include <cstdint>
#include <limits>

namespace lmm::detail::num {

template <class Real>
struct Traits;  // Scalar (lane type), Mask, lanes

template <class Real>
using Scalar = typename Traits<Real>::Scalar;
template <class Real>
using Mask = typename Traits<Real>::Mask;
template <class Real>
constexpr int lanes = Traits<Real>::lanes;

/// A compile-time constant in the kernel's number type (a broadcast for batches).
template <class Real>
inline Real constant(double x) {
    return Real(static_cast<Scalar<Real>>(x));
}

/// Largest finite value of the lane type: "no hit yet" and "no boundary on this axis".
/// Packet from lanes[0 .. lanes<Real>) of an array.
template <class Real>
inline Real load(const Scalar<Real>* in) {
    return Traits<Real>::load(in);
}

template <class Real>
inline Real infinity() {
    return Real(std::numeric_limits<Scalar<Real>>::max());
}

}  // namespace lmm::detail::num
