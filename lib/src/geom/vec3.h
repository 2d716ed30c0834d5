// Vec3<Real>: one vector text for scalars (a point) and batches (a packet of points, SoA).
#pragma once
#include "num/batch.h"

namespace lmm::detail {

template <class Real>
struct Vec3 {
    Real x, y, z;
    Vec3() = default;
    Vec3(Real x_, Real y_, Real z_) : x(x_), y(y_), z(z_) {}
    /// Broadcast a scalar vector into every lane.
    template <class S, class = std::enable_if_t<!std::is_same<S, Real>::value>>
    explicit Vec3(const Vec3<S>& v) : x(Real(v.x)), y(Real(v.y)), z(Real(v.z)) {}
    Real operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
};

template <class R>
inline Vec3<R> operator+(const Vec3<R>& a, const Vec3<R>& b) {
    return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <class R>
inline Vec3<R> operator-(const Vec3<R>& a, const Vec3<R>& b) {
    return {a.x - b.x, a.y - b.y, a.z - b.z};
}
template <class R>
inline Vec3<R> operator-(const Vec3<R>& a) {
    return {-a.x, -a.y, -a.z};
}
template <class R>
inline Vec3<R> operator*(const Vec3<R>& a, const R& s) {
    return {a.x * s, a.y * s, a.z * s};
}
template <class R>
inline Vec3<R> operator*(const R& s, const Vec3<R>& a) {
    return {a.x * s, a.y * s, a.z * s};
}
template <class R>
inline Vec3<R> mul(const Vec3<R>& a, const Vec3<R>& b) {
    return {a.x * b.x, a.y * b.y, a.z * b.z};
}
template <class R>
inline R dot(const Vec3<R>& a, const Vec3<R>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
template <class R>
inline Vec3<R> cross(const Vec3<R>& a, const Vec3<R>& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <class R>
inline R length(const Vec3<R>& a) {
    return num::sqrt(dot(a, a));
}
template <class R>
inline Vec3<R> normalize(const Vec3<R>& a) {
    return a * (num::constant<R>(1.0) / length(a));
}
template <class R>
inline Vec3<R> select(const num::Mask<R>& m, const Vec3<R>& a, const Vec3<R>& b) {
    return {num::select(m, a.x, b.x), num::select(m, a.y, b.y), num::select(m, a.z, b.z)};
}
template <class R>
inline Vec3<R> vmin(const Vec3<R>& a, const Vec3<R>& b) {
    return {num::min(a.x, b.x), num::min(a.y, b.y), num::min(a.z, b.z)};
}
template <class R>
inline Vec3<R> vmax(const Vec3<R>& a, const Vec3<R>& b) {
    return {num::max(a.x, b.x), num::max(a.y, b.y), num::max(a.z, b.z)};
}

/// Lane i of a packet of vectors, as a scalar vector.
template <class R>
inline Vec3<num::Scalar<R>> lane(const Vec3<R>& v, int i) {
    return {num::lane(v.x, i), num::lane(v.y, i), num::lane(v.z, i)};
}

}  // namespace lmm::detail
