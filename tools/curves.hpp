// curves.png of a training run, drawn with the renderer's PNG writer: episode return (left) and
// each agent's episode cost with the cost limit (right) against env-steps, as the paper's Fig. 9,
// with axis titles, ticks at round values and a legend; a run without finished episodes yet
// gets panels that say so.
#pragma once

#include <string>
#include <vector>

#include "tools/renderer.hpp"

namespace safehands {

struct CurvePoint {
  double env_steps, ep_ret, ep_cost[2];
};

Image render_curves(const std::vector<CurvePoint>& points, double cost_limit);
void write_curves_png(const std::string& path, const std::vector<CurvePoint>& points, double cost_limit);

}  // namespace safehands
