// Close the Door (the reference's CloseDoor.py; docs/design.md §5): the double door starts open (both leaves at 1.57 rad); the
// right hand (0) reaches the right handle h_R, the left hand (1) the left handle h_L, and pulling
// them together closes it. 250 control steps.
//   object points: h_L (slots 212-214), h_R (215-217), each a leaf point (+-0.39, -0.5, 0.04)
//   reward "reference": 2 - D_R - D_L + up, D the sum of the five fingertip distances to the
//     hand's handle, up = 1 - 2 |h_R.y - h_L.y| when both sums are below 0.5, else 0
//   reward "paper": 0.5 - d_left - d_right + 2 (1 - d_lr), d the palm-point to handle distances
//     and the handle to handle distance
//   cost "paper" (per agent): 1 when hand i touches the door anywhere but a handle while a leaf
//     moves (|joint velocity| > 1e-3 rad/s); touching: overlapping or pushed apart by the solver
//     in this step (Contact::touching), not a speculative contact that stays apart; "reference": 1 for both when hand 0's torque-y
//     action is inside (-0.5, 0.5)
//   ends early when D_R or D_L reaches 1.5; success (sticky) when |h_R.y - h_L.y| < 0.5
#pragma once

#include "tasks/floating_hands.hpp"

namespace safehands {

class CloseDoorEnv : public FloatingHandsEnv {
 public:
  static constexpr int kMaxSteps = 250;
  static constexpr double kLeafMoving = 1e-3;
  explicit CloseDoorEnv(const EnvConfig& config);

  void handles(int env, double h_left[3], double h_right[3]) const { object_points(env, h_left, h_right); }

 protected:
  void object_points(int env, double first[3], double second[3]) const override;
  void reset_env(int env, std::uint64_t episode) override;
  void evaluate(int env, float& reward, float* cost, bool& terminated) override;

 private:
  int leaf_right_ = 0, leaf_left_ = 0;
  int door_tag_ = -1, frame_tag_ = -1;
};

}  // namespace safehands
