// The C++ side of the Python tests' trajectory comparison: steps a task's VecEnv with the actions
// of a raw float32 file ([steps][N][2][act_dim]) and writes, per step, obs, state, reward and cost
// as raw float32, so the test can compare them byte for byte with the Python module's.
//   reference_rollout TASK NUM_ENVS SEED STEPS ACTIONS_FILE OUT_FILE
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tasks/vec_env.hpp"

int main(int argc, char** argv) {
  using namespace safehands;
  if (argc != 7) {
    std::fprintf(stderr, "usage: reference_rollout TASK NUM_ENVS SEED STEPS ACTIONS_FILE OUT_FILE\n");
    return 2;
  }
  EnvConfig c;
  c.num_envs = std::stoi(argv[2]);
  c.seed = std::stoull(argv[3]);
  const int steps = std::stoi(argv[4]);
  auto env = make_env(task_from_name(argv[1]), c);
  const size_t per_step = size_t(c.num_envs) * 2 * env->act_dim();
  std::vector<float> actions(per_step * steps);
  std::ifstream in(argv[5], std::ios::binary);
  if (!in.read(reinterpret_cast<char*>(actions.data()), std::streamsize(actions.size() * sizeof(float)))) {
    std::fprintf(stderr, "reference_rollout: %s holds fewer than %zu actions\n", argv[5], actions.size());
    return 2;
  }
  std::ofstream out(argv[6], std::ios::binary);
  auto write = [&](const std::vector<float>& v) { out.write(reinterpret_cast<const char*>(v.data()), std::streamsize(v.size() * sizeof(float))); };
  for (int t = 0; t < steps; ++t) {
    env->step(std::span<const float>(actions.data() + t * per_step, per_step));
    write(env->obs), write(env->state), write(env->reward), write(env->cost);
  }
  return out ? 0 : 1;
}
