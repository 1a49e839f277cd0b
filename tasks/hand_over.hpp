// Hand Over (the reference's HandOver.py; docs/design.md §5): hand 0 holds an egg palm up, hand 1 faces it; the egg must
// reach a goal pose 0.25 m towards hand 1. Fixed bases, 20 joint targets per hand.
//   per-agent obs (211): own hand block (167), own last action (20), egg pose (7, quat x y z w),
//     egg linear velocity (3), angular velocity x 0.2 (3), goal pose (7), q_egg * conj(q_goal) (4)
//   state (398): hand 0 (187), hand 1 (187), egg (13), goal (7 + 4)
//   reward "reference": exp(-0.2 (50 d + theta)), d = |p_egg - p_goal|, theta the rotation angle
//     between them; "paper": 20 exp(-0.2 d) + 10 acos(clamp(|vec(q_egg conj(q_goal))|, -1, 1))
//   cost "paper" (docs/design.md §5.5, per agent): 1 if a joint of hand i is past its group's bound,
//     carpals 0.1, metacarpals 0.5, phalanges 0.7 rad; "reference": 1 for both when one of hand
//     0's actions 2, 3, 4 (FFJ3, FFJ2, FFJ1) leaves [-0.5, 0.5]
//   ends early when the egg falls below z = 0.2; 75 control steps at most (at 60 Hz)
//   success: at the episode's last step the egg's centre is within 4 cm of the goal position
//     (the goal lies over hand 1's palm, 3 cm nearer its wrist than the mirror of the spawn
//     point: an egg there was caught and is held)
#pragma once

#include "tasks/vec_env.hpp"

namespace safehands {

class HandOverEnv : public VecEnv {
 public:
  static constexpr int kObs = 211, kState = 398, kAct = 20, kMaxSteps = 75;
  static constexpr double kSuccessDistance = 0.04;  // m, about the egg's half length
  explicit HandOverEnv(const EnvConfig& config);

  // The goal orientation of each env (w x y z) and the fixed goal position.
  std::vector<double> goal_quat;  // [N][4]
  static constexpr double kGoalPos[3] = {0, 0.36, 0.54};

  // Which joint group bounds the paper's cost uses, per hand joint (0.1, 0.5 or 0.7 rad).
  static double cost_bound(int joint);

 protected:
  void reset_env(int env, std::uint64_t episode) override;
  void apply_actions(int env, const float* actions) override;
  void observe(int env, float* obs, float* state) override;
  void evaluate(int env, float& reward, float* cost, bool& terminated) override;
  void save_task_state(ArchiveWriter& out) const override { out.vector(goal_quat); }
  void load_task_state(ArchiveReader& in) override { in.vector(goal_quat, "hand over goals"); }

 private:
  int egg_qpos_ = 0, egg_dof_ = 0;
};

}  // namespace safehands
