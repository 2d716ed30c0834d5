// Compile-time limits of the library. Each can be overridden with -D at build time; every
// size query reflects the compiled values.
#pragma once

/// Maximum ray tree depth (SPD rules: 5, the eye ray being depth 1).
#ifndef LMM_MAX_DEPTH
#define LMM_MAX_DEPTH 5
#endif

/// Maximum number of point lights a render can shade (per-point visibility sums live on the
/// stack).
#ifndef LMM_MAX_LIGHTS
#define LMM_MAX_LIGHTS 256
#endif

namespace lmm {
constexpr int max_depth = LMM_MAX_DEPTH;
constexpr int max_lights = LMM_MAX_LIGHTS;
}  // namespace lmm
