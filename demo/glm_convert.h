// Conversions between the library's lmm::Float3 and GLM's double vectors. Host-side geometry
// (NFF reader, benchmark scene edits) is done with GLM in double precision and converted to
// Float3 only where it enters the scene arrays; lib/ itself never sees GLM.
#pragma once
#include <glm/vec3.hpp>

#include "lmm/scene.h"

namespace lmm {

/// Rounds each component to float (the library's coordinate type).
inline Float3 to_float3(const glm::dvec3& v) {
    return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

/// Exact: every float is a double.
inline glm::dvec3 to_dvec3(const Float3& v) {
    return {v.x, v.y, v.z};
}

}  // namespace lmm
