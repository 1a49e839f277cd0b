// The task layouts `safehands info --task` prints: contiguous slices covering each array, and
// the named slices hold what their names say, read back from the physics after a step.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tasks/close_door.hpp"
#include "tasks/hand_observation.hpp"
#include "tasks/hand_over.hpp"
#include "tasks/layout.hpp"
#include "tasks/pen_cap.hpp"

namespace safehands {
namespace {

int covered(const std::vector<Slice>& slices) {
  int end = 0;
  for (const Slice& s : slices) {
    EXPECT_EQ(s.begin, end) << s.name << ": not contiguous";
    EXPECT_GT(s.size, 0) << s.name;
    end = s.begin + s.size;
  }
  return end;
}

std::vector<float> values(const float* array, const Slice& s) { return std::vector<float>(array + s.begin, array + s.begin + s.size); }

TEST(TaskLayout, NamedSlicesHoldWhatTheySay) {
  for (Task task : {Task::kHandOver, Task::kCloseDoor, Task::kOpenPenCap, Task::kClosePenCap}) {
    SCOPED_TRACE(task_name(task));
    EnvConfig config;
    config.num_envs = 2;
    const auto env = make_env(task, config);
    const TaskLayout t = task_layout(task);
    ASSERT_EQ(covered(t.obs), env->obs_dim());
    ASSERT_EQ(covered(t.state), env->state_dim());
    ASSERT_EQ(covered(t.action), env->act_dim());
    EXPECT_EQ(t.episode_steps, env->max_episode_steps());

    env->reset_all();
    const int act = env->act_dim();
    std::vector<float> actions(size_t(config.num_envs) * 2 * act);
    for (size_t i = 0; i < actions.size(); ++i) actions[i] = 0.5f * std::sin(0.7f * float(i));
    env->step(actions);

    const int e = 1;
    const float* obs = env->obs.data() + size_t(e) * 2 * env->obs_dim();
    const float* state = env->state.data() + size_t(e) * env->state_dim();
    const float* action0 = actions.data() + size_t(e) * 2 * act;
    // the last action, in each agent's observation and in the state
    for (int h = 0; h < 2; ++h) {
      const std::vector<float> applied(action0 + h * act, action0 + (h + 1) * act);
      EXPECT_EQ(values(obs + h * env->obs_dim(), find_slice(t.obs, "own hand: last action")), applied);
      EXPECT_EQ(values(state, find_slice(t.state, "hand " + std::to_string(h) + ": last action")), applied);
      // the state's hand part is the agent's own hand part
      EXPECT_EQ(values(state, find_slice(t.state, "hand " + std::to_string(h) + ": joint positions")),
                values(obs + h * env->obs_dim(), find_slice(t.obs, "own hand: joint positions")));
    }
    // the first joint position, scaled by its limits, from the physics
    const Scene& scene = env->scene();
    const Model& m = scene.model;
    const int jnt = m.dof_jnt[scene.hand_first_joint_dof[0]];
    const double q = env->physics().qpos.get(e, m.jnt_qposadr[jnt]), lo = m.jnt_range[jnt][0], hi = m.jnt_range[jnt][1];
    EXPECT_NEAR(obs[find_slice(t.obs, "own hand: joint positions").begin], (2 * q - hi - lo) / (hi - lo), 1e-6);
    // the object's position and the task's points
    const BodyPose object = body_pose(env->physics(), e, scene.object_body);
    const std::string object_name = task == Task::kHandOver ? "egg position" : task == Task::kCloseDoor ? "door root position" : "pen root position";
    const std::vector<float> position = values(obs, find_slice(t.obs, object_name));
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(position[k], float(object.pos[k])) << object_name;
    double first[3], second[3];
    const char* first_name = nullptr;
    const char* second_name = nullptr;
    if (task == Task::kHandOver) {
      const std::vector<float> goal = values(obs, find_slice(t.obs, "goal position"));
      for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(goal[k], float(HandOverEnv::kGoalPos[k]));
      continue;
    }
    if (task == Task::kCloseDoor) {
      static_cast<const CloseDoorEnv&>(*env).handles(e, first, second);
      first_name = "left handle point";
      second_name = "right handle point";
    } else {
      static_cast<const PenCapEnv&>(*env).pen_points(e, first, second);
      first_name = "cap point";
      second_name = "body point";
    }
    const std::vector<float> a = values(obs, find_slice(t.obs, first_name)), b = values(obs, find_slice(t.obs, second_name));
    for (int k = 0; k < 3; ++k) {
      EXPECT_FLOAT_EQ(a[k], float(first[k])) << first_name;
      EXPECT_FLOAT_EQ(b[k], float(second[k])) << second_name;
    }
  }
}

}  // namespace
}  // namespace safehands
