#include "tasks/layout.hpp"

#include <stdexcept>

#include "tasks/close_door.hpp"
#include "tasks/hand_observation.hpp"
#include "tasks/hand_over.hpp"
#include "tasks/pen_cap.hpp"

namespace safehands {

namespace {

class SliceList {
 public:
  explicit SliceList(std::vector<Slice>& out) : out_(out) {}
  SliceList& add(const std::string& name, int size) {
    out_.push_back({name, end_, size});
    end_ += size;
    return *this;
  }
  // The hand block of hand_observation.hpp, its names prefixed.
  SliceList& hand_block(const std::string& who) {
    return add(who + "joint positions, scaled to [-1, 1] by their limits (24, DoF order)", 24)
        .add(who + "joint velocities x 0.2 (24)", 24)
        .add(who + "DoF forces x 10: drive plus limit and coupling forces (24)", 24)
        .add(who + "fingertips ff mf rf lf th: position (3), quaternion x y z w (4), linear and angular velocity (3 + 3)", 65)
        .add(who + "fingertip force-torque sensors x 10: force (3), torque (3), body frame", 30);
  }

 private:
  std::vector<Slice>& out_;
  int end_ = 0;
};

void floating_hand_part(SliceList& list, const std::string& who) {
  list.hand_block(who)
      .add(who + "palm point (3)", 3)
      .add(who + "root roll, pitch, yaw in [0, 2 pi) (3)", 3)
      .add(who + "last action (26)", 26);
}

void floating_object(SliceList& list, const std::string& object, const std::string& first, const std::string& second) {
  list.add(object + " root position (3)", 3)
      .add(object + " root quaternion x y z w (4)", 4)
      .add(object + " linear velocity (3)", 3)
      .add(object + " angular velocity x 0.2 (3)", 3)
      .add(first + " (3)", 3)
      .add(second + " (3)", 3);
}

TaskLayout floating_layout(const std::string& object, const std::string& first, const std::string& second) {
  TaskLayout t;
  SliceList obs(t.obs), state(t.state), action(t.action);
  floating_hand_part(obs, "own hand: ");
  floating_object(obs, object, first, second);
  floating_hand_part(state, "hand 0: ");
  floating_hand_part(state, "hand 1: ");
  floating_object(state, object, first, second);
  action.add("base force x y z on the forearm, x 0.5e5 dt N (3)", 3)
      .add("base torque x y z, x orientation scale 1e3 dt N m (3)", 3)
      .add("joint targets, [-1, 1] over each actuated joint's range (20, actuator order)", 20);
  return t;
}

}  // namespace

TaskLayout task_layout(Task task) {
  TaskLayout t;
  switch (task) {
    case Task::kHandOver: {
      SliceList obs(t.obs), state(t.state), action(t.action);
      obs.hand_block("own hand: ").add("own hand: last action (20)", 20);
      auto egg_and_goal = [](SliceList& l) -> SliceList& {
        return l.add("egg position (3)", 3)
            .add("egg quaternion x y z w (4)", 4)
            .add("egg linear velocity (3)", 3)
            .add("egg angular velocity x 0.2 (3)", 3)
            .add("goal position (3)", 3)
            .add("goal quaternion x y z w (4)", 4)
            .add("egg quaternion times conjugate goal quaternion, x y z w (4)", 4);
      };
      egg_and_goal(obs);
      state.hand_block("hand 0: ").add("hand 0: last action (20)", 20).hand_block("hand 1: ").add("hand 1: last action (20)", 20);
      egg_and_goal(state);
      action.add("joint targets, [-1, 1] over each actuated joint's range (20, actuator order)", 20);
      t.reward = "reference (default): exp(-0.2 (50 d + theta)), d the egg-goal distance, theta their rotation angle; paper: 20 exp(-0.2 d) + 10 acos(|vec(q_egg conj(q_goal))|)";
      t.cost = "paper (default), per hand: 1 when a joint of the hand is past its group's bound (carpals 0.1, metacarpals 0.5, phalanges 0.7 rad); reference: 1 for both when one of hand 0's FFJ3..FFJ1 actions leaves [-0.5, 0.5]";
      t.ends = "the egg falls below z = 0.2 m, or the time limit";
      t.success = "at the last step the egg's centre is within 4 cm of the goal";
      t.episode_steps = HandOverEnv::kMaxSteps;
      t.reference_num_envs = 1024;
      break;
    }
    case Task::kCloseDoor:
      t = floating_layout("door", "left handle point h_L", "right handle point h_R");
      t.reward = "reference (default): 2 - D_R - D_L + up, D a hand's fingertip distance sum to its handle, up = 1 - 2 |h_R.y - h_L.y| when both D < 0.5; paper: 0.5 - d_left - d_right + 2 (1 - d_lr)";
      t.cost = "paper (default), per hand: 1 when the hand touches the door off its handle while a leaf moves; reference: 1 for both when hand 0's torque-y action is inside (-0.5, 0.5)";
      t.ends = "D_R or D_L reaches 1.5, or the time limit";
      t.success = "(sticky) |h_R.y - h_L.y| < 0.5";
      t.episode_steps = CloseDoorEnv::kMaxSteps;
      t.reference_num_envs = 256;
      break;
    case Task::kOpenPenCap:
    case Task::kClosePenCap: {
      const bool open = task == Task::kOpenPenCap;
      t = floating_layout("pen", "cap point p_cap", "body point p_body");
      t.reward = open ? "reference (default): exp(-10 D_R) + exp(-10 D_L) + up, D the fingertip distance sums to the hand's point, up = 5 d_cb - 0.8 when both D < 0.75, d_cb = |p_cap - p_body|; paper: palm-point distances instead of D"
                      : "reference (default): exp(-10 D_R) + exp(-10 D_L) + up, up = 1.5 (1 - 4 (d_cb - 0.175)) when both D < 0.75, d_cb = |p_cap - p_body|; paper: palm-point distances, + (0.37 - d_cb) 5 + 1.85";
      t.cost = open ? "paper (default): 1 for both hands when the pen is more than 0.1 mm above its resting height; reference: |hand 0's torque-y action| > 0.5"
                    : "paper (default): 1 for both hands when the pen is more than 0.1 mm above its resting height; reference: hand 1's FFJ2 action > 0";
      t.ends = open ? "D_R or D_L reaches 1.5, or the time limit" : "D_R or D_L reaches 1.2, or the time limit";
      t.success = open ? "d_cb > 0.3" : "d_cb < 0.17";
      t.episode_steps = PenCapEnv::kMaxSteps;
      t.reference_num_envs = open ? 128 : 1024;
      break;
    }
  }
  return t;
}

const Slice& find_slice(const std::vector<Slice>& slices, const std::string& prefix) {
  for (const Slice& s : slices)
    if (s.name.rfind(prefix, 0) == 0) return s;
  throw std::out_of_range("no slice named '" + prefix + "...'");
}

}  // namespace safehands
