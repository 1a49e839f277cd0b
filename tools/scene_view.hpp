// The direction pictures and replays of a task look at its scene from: the hands' side and above.
#pragma once

#include <array>

#include "tasks/scenes.hpp"

namespace safehands::tools {

inline std::array<double, 3> scene_view_direction(Task task) {
  switch (task) {
    case Task::kHandOver: return {1.0, 0.35, 0.75};
    case Task::kCloseDoor: return {1.0, -0.55, 0.55};
    default: return {0.9, -0.7, 0.8};
  }
}

}  // namespace safehands::tools
