// The parts of scene_validate that a render reads afresh from the SceneDesc it is given (the
// grid and light mesh hold the geometry, but materials, lights, background and camera come from
// the scene at each call, and a caller may change them between build and render). They cost
// O(materials + lights), so render_rows can afford them on every call.
#pragma once
#include "lmm/scene.h"

namespace lmm::detail {

/// Materials, lights, background and camera, with scene_validate's messages.
Status validate_shading(const SceneDesc& s, Diagnostic* diag);

/// Each part alone (light_mesh_compute reads only the lights from the scene).
Status validate_materials(const SceneDesc& s, Diagnostic* diag);
Status validate_lights(const SceneDesc& s, Diagnostic* diag);
Status validate_view(const SceneDesc& s, Diagnostic* diag);  // background and camera

}  // namespace lmm::detail
