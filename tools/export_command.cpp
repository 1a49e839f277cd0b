// safehands export: a run's policy (both actors) as a NumPy .npz of plain arrays, so that it runs
// anywhere numpy does. Layout (docs/python.md has the 20-line forward pass that reproduces eval):
//   spec.json            uint8 text: task, algorithm, iteration, obs_dim, act_dim and the layer
//                        list of the actor ("layernorm" n eps | "linear" in out | "elu")
//   agent<a>.layer<k>.W  [out, in] float32, b [out]        (linear layers)
//   agent<a>.layer<k>.gamma, .beta [n] float32             (layernorm layers)
//   agent<a>.std         [act_dim] the Gaussian head's standard deviation (mean actions ignore it)
#include <cstdio>
#include <nlohmann/json.hpp>

#include "tools/commands.hpp"
#include "tools/npz.hpp"
#include "tools/run_policy.hpp"

namespace safehands::tools {

int export_command(const ExportOptions& o) {
  RunPolicy p = load_run_policy(o.run_dir, o.checkpoint);
  NpzWriter npz;
  nlohmann::json spec;
  spec["task"] = p.config.task;
  spec["algorithm"] = p.config.algo;
  spec["checkpoint"] = o.checkpoint;
  spec["iteration"] = p.iteration;
  spec["obs_dim"] = p.obs_dim;
  spec["act_dim"] = p.act_dim;
  spec["agents"] = 2;
  nlohmann::json layers = nlohmann::json::array();
  for (const auto& l : p.agents[0].actor.layers) {
    using Layer = rl::Mlp<float>::Layer;
    if (l.kind == Layer::kLinear) layers.push_back({{"kind", "linear"}, {"in", l.W.cols()}, {"out", l.W.rows()}});
    else if (l.kind == Layer::kLayerNorm) layers.push_back({{"kind", "layernorm"}, {"n", l.gamma.size()}, {"eps", l.eps}});
    else layers.push_back({{"kind", "elu"}});
  }
  spec["layers"] = layers;
  npz.add_text("spec.json", spec.dump(1));
  for (int a = 0; a < 2; ++a) {
    const std::string agent = "agent" + std::to_string(a);
    const auto& net = p.agents[a].actor;
    for (size_t k = 0; k < net.layers.size(); ++k) {
      const auto& l = net.layers[k];
      const std::string prefix = agent + ".layer" + std::to_string(k) + ".";
      using Layer = rl::Mlp<float>::Layer;
      if (l.kind == Layer::kLinear) {
        const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> W = l.W;  // numpy's order
        npz.add(prefix + "W", {long(W.rows()), long(W.cols())}, W.data());
        npz.add(prefix + "b", {long(l.b.size())}, l.b.data());
      } else if (l.kind == Layer::kLayerNorm) {
        npz.add(prefix + "gamma", {long(l.gamma.size())}, l.gamma.data());
        npz.add(prefix + "beta", {long(l.b.size())}, l.b.data());
      }
    }
    const Eigen::VectorXf std = p.agents[a].dist.std();
    npz.add(agent + ".std", {long(std.size())}, std.data());
  }
  npz.write(o.out);
  std::printf("wrote %s: %s %s, checkpoint %s (iteration %ld), obs %d, actions %d per agent\n", o.out.c_str(),
              p.config.task.c_str(), p.config.algo.c_str(), o.checkpoint.c_str(), p.iteration, p.obs_dim, p.act_dim);
  return 0;
}

}  // namespace safehands::tools
