// Status codes and diagnostics returned by every setup and render entry point.
// The library never throws, aborts or keeps a global "last error": a call returns a Status and,
// when the caller passes a Diagnostic, fills it with a message naming the parameter at fault.
#pragma once
#include <cstddef>
#include <cstdint>

namespace lmm {

enum class Status : int32_t {
    ok = 0,
    invalid_argument = -1,  // a parameter is out of its documented domain (NaN, <= 0, ...)
    buffer_too_small = -2,  // caller memory is smaller than the size query said
    misaligned = -3,        // caller memory does not have the documented alignment
    out_of_range = -4,      // a count or index exceeds what the compiled configuration holds
    unsupported = -5,       // the request needs a feature this build does not have
    degenerate_scene = -6,  // no primitives, an empty bounding box, or a primitive of zero size
};

/// Short constant name of a status ("ok", "invalid_argument", ...).
const char* status_name(Status s);

/// Optional detail for a failed call. `bytes_needed` is set with buffer_too_small.
struct Diagnostic {
    Status status = Status::ok;
    size_t bytes_needed = 0;
    char message[200] = {};
};

/// Memory handed to the library must be aligned to this many bytes (one AVX-512 register).
constexpr size_t memory_alignment = 64;

}  // namespace lmm
