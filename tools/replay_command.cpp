// safehands replay: K evaluation episodes (mean actions; or a zero or random policy without a
// run) recorded and written as one self-contained HTML page (tools/replay.hpp). Nothing is
// written when the run, its checkpoint or the task is not there.
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "tools/commands.hpp"
#include "tools/replay.hpp"

namespace safehands::tools {

int replay_command(const ReplayOptions& o) {
  if (o.episodes < 1 || o.episodes > 64) throw std::invalid_argument("--episodes must be in [1, 64]");
  std::unique_ptr<VecEnv> env;
  const Replay replay = record_episodes({o.run_dir, o.checkpoint, o.task, o.policy, o.seed}, o.episodes, env);
  const std::string out = !o.out.empty()        ? o.out
                          : !o.run_dir.empty() ? o.run_dir + "/replay-" + o.checkpoint + ".html"
                                                : o.task + "-" + o.policy + ".html";
  const std::string page = replay_html(env->scene().model, replay);
  write_file_atomically(out, page);
  int successes = 0;
  for (const ReplayEpisode& e : replay.episodes) successes += e.success;
  std::printf("wrote %s: %s, %zu episodes, %d frames, %d successes, %.2f MB\n", out.c_str(), replay.task.c_str(),
              replay.episodes.size(), replay.frames, successes, page.size() / 1e6);
  return 0;
}

}  // namespace safehands::tools
