// x86 port: the SIMD path runs on xsimd's widest architecture for the compiler flags
// (ARCHFLAGS: -march=native by default; -march=x86-64-v2 gives SSE4.2, x86-64-v3 AVX2+FMA,
// x86-64-v4 AVX-512). Without any SIMD architecture the kernels run on scalar float.
#pragma once
#include <xsimd/xsimd.hpp>

namespace lmm::port {
#ifdef XSIMD_NO_SUPPORTED_ARCHITECTURE
using Real = float;
constexpr const char* arch_name = "scalar";
#else
using Real = xsimd::batch<float>;
constexpr const char* arch_name = xsimd::default_arch::name();
#endif
}  // namespace lmm::port
