// The contact benchmark scene: a hand-sized set of capsules grasping a ball. A palm box fixed to
// the world carries five 3-link capsule fingers (15 hinges, each with a position servo), which
// close around a free ball resting on the palm: 3 to 10 active contacts per step. Palm and
// fingers are one articulation, so only ball-palm and ball-finger pairs are tested.
#pragma once

#include "engine/model.hpp"

namespace safehands {

inline constexpr double kGraspBallRadius = 0.035;

Model capsule_grasp_scene();

// Servo targets that close the fingers around the ball (curl per joint, rad).
double capsule_grasp_curl(int finger, int link);

}  // namespace safehands
