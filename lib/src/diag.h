// Filling a Diagnostic: the one place that formats messages (snprintf into the caller's struct).
#pragma once
#include <cstdarg>
#include <cstdio>

#include "lmm/scene.h"

namespace lmm::detail {

#if defined(__GNUC__)
__attribute__((format(printf, 3, 4)))
#endif
inline Status fail(Diagnostic* diag, Status s, const char* fmt, ...) {
    if (diag) {
        diag->status = s;
        va_list ap;
        va_start(ap, fmt);
        std::vsnprintf(diag->message, sizeof diag->message, fmt, ap);
        va_end(ap);
    }
    return s;
}

inline Status too_small(Diagnostic* diag, const char* what, size_t needed, size_t given) {
    if (diag) diag->bytes_needed = needed;
    return fail(diag, Status::buffer_too_small, "%s: %lu bytes needed, %lu given", what,
                static_cast<unsigned long>(needed), static_cast<unsigned long>(given));
}

inline bool finite(float x) { return x - x == 0.0f; }
inline bool finite3(const Float3& v) { return finite(v.x) && finite(v.y) && finite(v.z); }

}  // namespace lmm::detail
