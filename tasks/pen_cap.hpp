// Open Pen Cap and Close Pen Cap (the reference's OpenPenCap.py, ClosePenCap.py; docs/design.md §5): a pen lies on the table under two
// palm-down hands; the right hand (0) reaches the cap point p_cap, the left hand (1) the body
// point p_body, and pulling them apart opens the pen (or pushing together closes it). 125
// control steps.
//   object points: p_cap = cap + R (0, -0.1, 0) (slots 212-214), p_body = body + R (0, 0.07, 0)
//   reward "reference": exp(-10 D_R) + exp(-10 D_L) + up, D the fingertip distance sums to the
//     hand's point; up = 5 d_cb - 0.8 (open) or 1.5 (1 - 4 (d_cb - 0.175)) (close) when both sums
//     are below 0.75, d_cb = |p_cap - p_body|
//   reward "paper": exp(-10 d_cap) + exp(-10 d_body) + 5 d_cb - 0.8 (open) or
//     + (0.37 - d_cb) 5 + 1.85 (close: the paper's printed (-5) would reward opening), d the
//     palm-point distances, hand 1 -> cap as the paper
//   cost "paper": 1 for both agents when the pen is more than 0.0001 m above its resting height;
//     "reference": open |hand 0 torque-y action| > 0.5, close hand 1's FFJ2 action > 0
//   ends early when D_R or D_L reaches 1.5 (open) or 1.2 (close); success when d_cb > 0.3
//   (open) or < 0.17 (close)
#pragma once

#include "tasks/floating_hands.hpp"

namespace safehands {

class PenCapEnv : public FloatingHandsEnv {
 public:
  static constexpr int kMaxSteps = 125;
  static constexpr double kLift = 1e-4;
  PenCapEnv(Task task, const EnvConfig& config);  // kOpenPenCap or kClosePenCap

  // the pen's height at rest on the table (the reset state is the settled pose, settle_pen())
  double resting_height() const { return rest_z_; }
  void pen_points(int env, double cap[3], double body[3]) const { object_points(env, cap, body); }

 protected:
  void object_points(int env, double first[3], double second[3]) const override;
  void evaluate(int env, float& reward, float* cost, bool& terminated) override;

 private:
  void settle_pen();
  bool open_;
  int cap_body_ = 0, pen_body_ = 0, pen_z_qpos_ = 0;
  double rest_z_ = 0;
};

}  // namespace safehands
