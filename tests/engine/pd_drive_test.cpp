// Position drives: the implicit scheme tracks a step target with the Shadow Hand's finger gains
// at 120 Hz, and the same gains integrated explicitly diverge on a light link.
#include <gtest/gtest.h>

#include <cmath>

#include "constraint/step.hpp"

namespace safehands {
namespace {

// A distal-phalanx-like link: 10 g, COM 15 mm out, 1e-5 kg m^2, gravity off; kp 1, kd 0.1.
Model finger_joint(double armature, bool with_actuator) {
  ModelBuilder b;
  BodySpec s;
  s.name = "distal";
  s.joint.name = "J0";
  s.joint.type = JointType::kRevolute;
  s.joint.axis = {1, 0, 0};
  s.joint.armature = armature;
  s.mass = 0.010;
  s.com = {0, 0, 0.015};
  s.inertia = {1e-5, 1e-5, 1e-5, 0, 0, 0};
  s.gravity = false;
  b.add_body(s);
  if (with_actuator) b.add_actuator({"A0", "J0", 1.0, 0.1, 0.9});
  return b.compile();
}

// Runs 1 s toward target 1.0 rad; returns final |error| and the largest |q| seen. The explicit
// variant computes the same PD law from the start-of-step state and applies it as a torque.
std::pair<double, double> track(const Model& m, bool explicit_pd, double effort = 0.9) {
  Data<double> d(m, 1);
  double worst = 0;
  for (int k = 0; k < 120; ++k) {
    if (explicit_pd) {
      const double q = d.qpos.get(0, 0), v = d.qvel.get(0, 0);
      const double tau = std::clamp(1.0 * (1.0 - q) - 0.1 * v, -effort, effort);
      d.qfrc_applied.set(0, 0, tau);
    } else {
      d.ctrl.set(0, 0, 1.0);
    }
    step(m, d);
    worst = std::max(worst, std::abs(d.qpos.get(0, 0)));
    if (!std::isfinite(worst)) break;
  }
  return {std::abs(d.qpos.get(0, 0) - 1.0), worst};
}

TEST(PdDrive, ImplicitTracksStepTargetWithReferenceGains) {
  for (double armature : {0.001, 0.0}) {
    const auto [err, peak] = track(finger_joint(armature, true), false);
    // the critically over-damped servo settles within 1 s to 1e-3 rad and never overshoots
    EXPECT_LT(err, 1e-3) << "armature " << armature;
    EXPECT_LT(peak, 1.0 + 1e-6) << "armature " << armature;
  }
}

TEST(PdDrive, ExplicitSchemeDivergesWithoutArmature) {
  // I_joint = 1e-5 + 0.01 * 0.015^2 = 1.225e-5: dt kd / I = 6.8 > 2, outside the stability
  // region of explicit damping, so the unclamped explicit servo blows up ...
  const auto [err, peak] = track(finger_joint(0.0, false), true, kInf);
  EXPECT_TRUE(!std::isfinite(peak) || peak > 1e3) << "peak " << peak << " err " << err;
  // ... and with the effort limit it chatters between the limits instead of settling
  const auto [err_clamped, peak_clamped] = track(finger_joint(0.0, false), true, 0.9);
  EXPECT_GT(err_clamped, 0.1) << "peak " << peak_clamped;
}

TEST(PdDrive, EffortLimitClampsTheDrive) {
  // a huge step: the drive saturates at 0.9 N m, so the acceleration equals 0.9 / I exactly
  const Model m = finger_joint(0.001, true);
  Data<double> d(m, 1);
  d.ctrl.set(0, 0, 1.5);
  Model stiff = m;
  stiff.actuator_kp[0] = 1000.0;
  step(stiff, d);
  const double I = 1e-5 + 0.01 * 0.015 * 0.015 + 0.001;
  EXPECT_NEAR(d.qacc.get(0, 0), 0.9 / I, 1e-9 * 0.9 / I);
  EXPECT_NEAR(d.actuator_force.get(0, 0), 0.9, 1e-12);
}

}  // namespace
}  // namespace safehands
