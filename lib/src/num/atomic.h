// Atomic operations on the 32-bit words of the light mesh block that threads share (node
// certificates while rendering, the init's counts while classifying bricks). 32-bit words
// are lock-free on every target of the library (x86, AArch64, ARMv7-M, RISC-V with the A
// extension). A single-threaded target without atomic instructions (ARMv6-M) builds with
// LMM_NO_ATOMICS=1: plain loads and stores, and the caller must then not render or init from
// more than one thread.
#pragma once
#include <cstdint>

#ifndef LMM_NO_ATOMICS
#define LMM_NO_ATOMICS 0
#endif

namespace lmm::detail::atomic {

#if LMM_NO_ATOMICS
inline uint32_t load_relaxed(const uint32_t* p) { return *p; }
inline uint32_t load_acquire(const uint32_t* p) { return *p; }
inline void fetch_or(uint32_t* p, uint32_t v) { *p |= v; }
inline uint32_t fetch_add(uint32_t* p, uint32_t v) { return (*p += v) - v; }
inline void fetch_and(uint32_t* p, uint32_t v) { *p &= v; }
inline void fetch_xor_release(uint32_t* p, uint32_t v) { *p ^= v; }
/// Replaces *p by desired if it holds *expected; else loads *p into *expected.
inline bool compare_exchange_acquire(uint32_t* p, uint32_t* expected, uint32_t desired) {
    if (*p != *expected) return *expected = *p, false;
    *p = desired;
    return true;
}
#else
inline uint32_t load_relaxed(const uint32_t* p) { return __atomic_load_n(p, __ATOMIC_RELAXED); }
inline uint32_t load_acquire(const uint32_t* p) { return __atomic_load_n(p, __ATOMIC_ACQUIRE); }
inline void fetch_or(uint32_t* p, uint32_t v) { __atomic_fetch_or(p, v, __ATOMIC_RELAXED); }
/// Adds v and returns the old value; release, so that a reader that acquires the sum sees the
/// writes made before (light_mesh_init_bricks counts its finished candidates so).
inline uint32_t fetch_add(uint32_t* p, uint32_t v) {
    return __atomic_fetch_add(p, v, __ATOMIC_RELEASE);
}
inline void fetch_and(uint32_t* p, uint32_t v) { __atomic_fetch_and(p, v, __ATOMIC_RELAXED); }
inline void fetch_xor_release(uint32_t* p, uint32_t v) {
    __atomic_fetch_xor(p, v, __ATOMIC_RELEASE);
}
/// Replaces *p by desired if it holds *expected; else loads *p into *expected.
inline bool compare_exchange_acquire(uint32_t* p, uint32_t* expected, uint32_t desired) {
    return __atomic_compare_exchange_n(p, expected, desired, true, __ATOMIC_ACQUIRE,
                                       __ATOMIC_RELAXED);
}
#endif

}  // namespace lmm::detail::atomic
