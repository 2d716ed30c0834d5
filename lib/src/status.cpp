#include "lmm/status.h"

namespace lmm {

const char* status_name(Status s) {
    switch (s) {
        case Status::ok: return "ok";
        case Status::invalid_argument: return "invalid_argument";
        case Status::buffer_too_small: return "buffer_too_small";
        case Status::misaligned: return "misaligned";
        case Status::out_of_range: return "out_of_range";
        case Status::unsupported: return "unsupported";
        case Status::degenerate_scene: return "degenerate_scene";
    }
    return "unknown";
}

}  // namespace lmm
