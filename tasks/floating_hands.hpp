// The door and pen tasks' common part (docs/design.md §5.2): two hands on floating
// bases with 26 actions each, [force x y z, torque x y z, 20 joint targets]; the force
// a * dt * 0.5 * 1e5 N and torque a * dt * orientation_scale * 1e3 N m act on the forearm (body 1)
// in world axes, dt the control period (1/60 s). The observation per agent (218):
//   own hand block (167), palm point (3), root roll / pitch / yaw in [0, 2 pi) (3), own action
//   (26), object root pose (7), linear velocity (3), angular velocity x 0.2 (3), two object
//   points (3 + 3): the door's h_L, h_R or the pen's p_cap, p_body
// and the state (417): hand 0 (199), hand 1 (199), the object part (19). Resets are deterministic:
// the hands' roots and joints back to the scene's reset state, the object's joints as the task
// says. The task adds its object points, reward and cost.
#pragma once

#include <array>

#include "tasks/vec_env.hpp"

namespace safehands {

class FloatingHandsEnv : public VecEnv {
 public:
  static constexpr int kObs = 218, kState = 417, kAct = 26, kHandPart = 167 + 3 + 3 + 26;

  // N and N m per unit action on the forearm (the force law above)
  double base_force_scale() const { return force_scale_; }
  double base_torque_scale() const { return torque_scale_; }

 protected:
  FloatingHandsEnv(Task task, const EnvConfig& config, int max_steps, double orientation_scale);

  // The task's two object points in world coordinates (slots 212-214, 215-217).
  virtual void object_points(int env, double first[3], double second[3]) const = 0;

  void reset_env(int env, std::uint64_t episode) override;
  void apply_actions(int env, const float* actions) override;
  void observe(int env, float* obs, float* state) override;

  // World points of a hand: the palm point and the five fingertip points (distal + R (0, 0, 0.02)).
  void palm_point(int env, int hand, double out[3]) const;
  void fingertip_points(int env, int hand, double out[5][3]) const;
  // The sum over a hand's fingertips of their distances to a point.
  double fingertip_distance_sum(int env, int hand, const double point[3]) const;
  // A point fixed in a body, in world coordinates.
  void body_point(int env, int body, const double local[3], double out[3]) const;

  double force_scale_, torque_scale_;
};

}  // namespace safehands
