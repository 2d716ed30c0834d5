// gtest wrappers of stability_render.h for the stability tests.
#pragma once
#include <gtest/gtest.h>

#include <string>

#include "stability_render.h"

namespace lmm::stability {

inline ::testing::AssertionResult render_both(const SceneDesc& sc, Path path, float h, float ki,
                                              Rendered* out, double ambient = 0.05) {
    std::string err;
    if (!render_pair(sc, path, h, ki, out, &err, ambient))
        return ::testing::AssertionFailure() << err;
    return ::testing::AssertionSuccess();
}

}  // namespace lmm::stability
