// Replays: a task's episodes recorded step by step (every body's pose, the contacts, reward and
// each agent's cost) and written as one self-contained HTML page that draws them with three.js,
// offline (tools/replay_viewer.html). Poses are quantised: positions to 0.1 mm (int32), unit
// quaternions to 1/32767 (int16).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <memory>

#include "tasks/vec_env.hpp"

namespace safehands::tools {

struct ReplayEpisode {
  int start = 0, length = 0;  // first frame and frames (= control steps)
  bool success = false;
  std::vector<float> reward;  // [length]
  std::vector<float> cost[2];  // [length] per agent
};

struct Replay {
  std::string task, algorithm, checkpoint;  // the header
  long iteration = -1;
  double cost_limit = 25, control_hz = 60;
  int bodies = 0, frames = 0;
  std::vector<std::int32_t> positions;     // [frames][bodies][3], 0.1 mm
  std::vector<std::int16_t> quaternions;   // [frames][bodies][4] w x y z, x 32767
  std::vector<std::int32_t> contact_offset;    // [frames + 1]
  std::vector<std::int32_t> contact_positions; // [contacts][3], 0.1 mm
  std::vector<std::int16_t> contact_normals;   // [contacts][3], x 32767
  std::vector<ReplayEpisode> episodes;
};

// Actions [N][2][act_dim] for the observations [N][2][obs_dim] of the env's N envs.
using ReplayPolicy = std::function<void(const VecEnv& env, std::vector<float>& actions)>;

// Runs one episode in each env of `env` (freshly reset) with `policy` and records it: frame k of
// an episode is the state before its step k + 1 (the episode's last state, after its last step,
// is the next episode's start in the env and is not kept).
Replay record_replay(VecEnv& env, const ReplayPolicy& policy);

// What to record: a run's policy (mean actions, on eval's envs) or a task with zero or random
// actions. Throws, naming what is missing or wrong, before anything is recorded.
struct ReplaySource {
  std::string run_dir, checkpoint = "best";
  std::string task, policy = "zero";
  unsigned long long seed = 1;
};
// Records `episodes` episodes (one env each); `env` receives the env they ran in.
Replay record_episodes(const ReplaySource& source, int episodes, std::unique_ptr<VecEnv>& env);

// One recorded frame as body poses (xpos, xmat) of a one-env Data, for the ray caster.
Data<double> replay_frame(const Model& m, const Replay& r, int frame);

// The page, with three.js and the recording inlined.
std::string replay_html(const Model& model, const Replay& replay);

enum class ReplayAsset { kThreeJs, kOrbitControls, kThreeLicense, kViewer };
std::string_view replay_asset(ReplayAsset a);

}  // namespace safehands::tools
