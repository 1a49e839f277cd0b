// VecEnv: N environments of one task stepped together, Isaac-Gym style. Every buffer is
// allocated once, row-major per env:
//   obs          [N][2][obs_dim]   per-agent observations (agent i = hand i), clipped to [-5, 5]
//   state        [N][state_dim]    the centralized state, clipped to [-5, 5]
//   reward       [N]               shared by both agents (the reference's team reward)
//   cost         [N][2]            per agent
//   terminated   [N], truncated [N]   this step ended the episode (early end / time limit)
//   final_obs    [N][2][obs_dim], final_state [N][state_dim]   for envs that ended this step:
//                the last observation of the episode; obs then already holds the next
//                episode's first observation (auto-reset in place, in the same step)
//   success [N] (the task's flag, sticky within an episode), final_success [N] (the flag of the
//                episode that ended this step, as final_obs)
// step(actions [N][2][act_dim], each in [-1, 1]) applies the actions, runs `substeps` physics
// steps (2 at 60 Hz control, 6 at 20 Hz), computes everything and resets finished envs.
// Actions outside [-1, 1] are clamped; NaN actions are replaced by 0 and counted; a wrong size
// throws. An env whose physics faults (NaN, runaway speed) is ended and reset, and counted.
// Same seed, same results, for any thread count.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "collision/contact_data.hpp"
#include "engine/data.hpp"
#include "tasks/scenes.hpp"

namespace safehands {

enum class RewardKind { kReference, kPaper };  // the reference code's formulas, or the paper's
enum class CostKind { kPaper, kReference };    // the paper's state-based costs, or the code's action thresholds
const char* reward_kind_name(RewardKind k);
RewardKind reward_kind_from_name(const std::string& name);  // throws std::invalid_argument listing the valid names
const char* cost_kind_name(CostKind k);
CostKind cost_kind_from_name(const std::string& name);

struct EnvConfig {
  int num_envs = 1024;
  // physics steps per action: 2 (60 Hz control) or 6 (20 Hz, the paper's text). Episodes last
  // the same simulated time whatever the rate (round(reference length x 2 / substeps) control
  // steps), and the floating bases' force per unit action stays the reference's N and N m.
  int substeps = 2;
  std::uint64_t seed = 1;
  // The global index of env 0: the envs draw their resets as envs first_env .. first_env + N - 1
  // of one set (rank r of a data-parallel run of N envs per rank has r N).
  std::uint64_t first_env = 0;
  RewardKind reward = RewardKind::kReference;
  CostKind cost = CostKind::kPaper;
};

class VecEnv {
 public:
  using Physics = Data<PackF>;
  static constexpr int kAgents = 2;

  virtual ~VecEnv() = default;
  const Scene& scene() const { return scene_; }
  const EnvConfig& config() const { return config_; }
  int num_envs() const { return config_.num_envs; }
  int obs_dim() const { return obs_dim_; }
  int state_dim() const { return state_dim_; }
  int act_dim() const { return act_dim_; }
  int max_episode_steps() const { return max_steps_; }  // control steps at this config's substeps

  // Resets every env (episode counters restart) and fills obs/state.
  void reset_all();
  // Changes the seed later resets draw from (the buffers stay where they are).
  void reseed(std::uint64_t seed) { config_.seed = seed; }
  void step(std::span<const float> actions);

  // A bit-exact snapshot of all envs (physics, contacts, buffers, counters, task state) for
  // checkpoints: an env loaded from it steps exactly as the saved one would have. load throws
  // std::runtime_error if the snapshot is of another task, size, seed or option set.
  void save(ArchiveWriter& out) const;
  void load(ArchiveReader& in);

  std::vector<float> obs, state, reward, cost, final_obs, final_state;
  std::vector<std::uint8_t> terminated, truncated;
  std::vector<std::uint8_t> success;      // [N] the task's success flag, sticky within an episode
  std::vector<std::uint8_t> final_success;  // [N] for envs that ended this step: their episode's flag
  std::vector<int> episode_step;          // [N] control steps taken in the current episode
  std::vector<std::int64_t> episode;      // [N] episodes started so far
  std::int64_t nan_actions = 0;           // NaN action entries replaced by 0
  std::int64_t physics_faults = 0;        // envs ended because their physics went bad
  struct Times {
    double physics = 0, observe = 0, reset = 0;  // seconds spent in step(), by part
  } times;

  // Bytes that grow with the env count, per env, by part: the physics state (Data), the contact
  // lists and solver state (ContactData), and the env's own buffers (observations, rewards, ...).
  struct Footprint {
    size_t physics = 0, contacts = 0, buffers = 0;
  };
  Footprint bytes_per_env() const;

  // Physics state, for tests and tools.
  Physics& physics() { return *data_; }
  const Physics& physics() const { return *data_; }
  ContactData& contacts() { return *contacts_; }
  const ContactData& contacts() const { return *contacts_; }
  const ContactModel& contact_model() const { return *contact_model_; }

 protected:
  // max_steps: the episode length in control steps at 60 Hz (2 substeps), the reference's
  VecEnv(Scene scene, const EnvConfig& config, int obs_dim, int state_dim, int act_dim, int max_steps);

  // The task's parts, per env; they must not touch other envs.
  virtual void reset_env(int env, std::uint64_t episode) = 0;       // sets qpos/qvel/ctrl
  virtual void apply_actions(int env, const float* actions) = 0;    // [2][act_dim], clamped
  virtual void observe(int env, float* obs, float* state) = 0;       // [2][obs_dim], [state_dim]
  // reward, per-agent cost, and whether the episode ends early, after observe()
  virtual void evaluate(int env, float& reward, float* cost, bool& terminated) = 0;
  // Per-env task state beyond the physics (Hand Over's goals), for snapshots; the door and pen
  // tasks derive everything from the physics and keep none.
  virtual void save_task_state(ArchiveWriter&) const {}
  virtual void load_task_state(ArchiveReader&) {}

  Scene scene_;
  EnvConfig config_;
  int obs_dim_, state_dim_, act_dim_, max_steps_;
  std::unique_ptr<ContactModel> contact_model_;
  std::unique_ptr<Physics> data_;
  std::unique_ptr<ContactData> contacts_;
  std::vector<float> last_actions_;       // [N][2][act_dim] the actions applied this step
  std::vector<std::uint8_t> faulted_;     // [N] physics faulted in this step's substeps
  // the fingertips' spatial momentum at the start of the last physics step, for the sensors
  std::vector<double> fingertip_momentum_;  // [N][2 hands][5][6]
  const double* fingertip_momentum(int env, int hand) const {
    return fingertip_momentum_.data() + (static_cast<size_t>(env) * kAgents + hand) * 30;
  }

 private:
  void finish_observation(int env);
  void record_fingertip_momentum(int env);  // from the kinematics last computed
};

std::unique_ptr<VecEnv> make_env(Task task, const EnvConfig& config);
Task task_from_name(const std::string& name);  // throws std::invalid_argument on unknown names

}  // namespace safehands
