// curves.png of a training run, drawn with the renderer's PNG writer: episode return (left) and
// each agent's episode cost with the cost limit (right) against env-steps, as the paper's Fig. 9.
#pragma once

#include <string>
#include <vector>

namespace safehands {

struct CurvePoint {
  double env_steps, ep_ret, ep_cost[2];
};

void write_curves_png(const std::string& path, const std::vector<CurvePoint>& points, double cost_limit);

}  // namespace safehands
