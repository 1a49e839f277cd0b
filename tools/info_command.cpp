// safehands info --model FILE: what a URDF becomes in our Model: bodies, joints, actuators,
// couplings and collision geoms, with the sizes a user checks first.
// safehands info --task T: what the task's observation, state and action hold (named slices),
// its reward, cost, episode end and success, its length and env counts.
#include <cstdio>

#include "robots/shadow_hand.hpp"
#include "robots/urdf_loader.hpp"
#include "tasks/layout.hpp"
#include "tasks/vec_env.hpp"
#include "tools/commands.hpp"
#include "tools/run_config.hpp"

namespace safehands::tools {

namespace {
void print_slices(const char* title, const std::vector<Slice>& slices) {
  const int total = slices.empty() ? 0 : slices.back().begin + slices.back().size;
  std::printf("\n%s (%d values):\n", title, total);
  for (const Slice& s : slices) std::printf("  %3d-%-3d  %s\n", s.begin, s.begin + s.size - 1, s.name.c_str());
}
}  // namespace

int task_info_command(const std::string& task_name) {
  const Task task = task_from_name(task_name);
  const TaskLayout t = task_layout(task);
  const RunConfig defaults = default_config(task_name, "macpao");
  std::printf("%s: two agents, one per hand; episodes of %d control steps at 60 Hz (2 physics substeps each);\n"
              "%d envs by default (configs/tasks/%s.yaml), the reference runs %d\n",
              task_name.c_str(), t.episode_steps, defaults.env.num_envs, task_name.c_str(), t.reference_num_envs);
  print_slices("observation per agent", t.obs);
  print_slices("state (the critics' input)", t.state);
  print_slices("action per agent, each in [-1, 1]", t.action);
  std::printf("\njoints, DoF order:");
  for (const char* j : shadow_hand::kJointNames) std::printf(" %s", j);
  std::printf("\nactuators, action order:");
  for (int d : shadow_hand::kActuatedDofs) std::printf(" %s", shadow_hand::kJointNames[d]);
  std::printf("\n\nreward:  %s\ncost:    %s\nends:    %s\nsuccess: %s\n", t.reward.c_str(), t.cost.c_str(),
              t.ends.c_str(), t.success.c_str());
  return 0;
}

int info_command(const std::string& path) {
  const Model m = load_urdf(path);
  double mass = 0;
  for (double b : m.body_mass) mass += b;
  std::printf("%s: %d bodies (%.4g kg), %d joints, nq %d, nv %d, %d actuators, %d couplings, %d geoms, %d meshes\n",
              path.c_str(), m.nbody - 1, mass, m.njnt, m.nq, m.nv, m.nu, m.ncoupling, m.ngeom, int(m.meshes.size()));
  std::printf("\nbodies (name, parent, mass kg, COM m):\n");
  for (int b = 1; b < m.nbody; ++b)
    std::printf("  %-24s %-24s %9.5f  (%.4f %.4f %.4f)\n", m.body_name[b].c_str(), m.body_name[m.body_parent[b]].c_str(),
                m.body_mass[b], m.body_com[b][0], m.body_com[b][1], m.body_com[b][2]);
  std::printf("\njoints (name, type, body, axis, range, damping, armature):\n");
  for (int j = 0; j < m.njnt; ++j) {
    const int dof = m.jnt_dofadr[j];
    char range[64] = "unlimited";
    if (m.jnt_limited[j]) std::snprintf(range, sizeof(range), "[%.4f, %.4f]", m.jnt_range[j][0], m.jnt_range[j][1]);
    std::printf("  %-24s %-10s %-22s (%.3f %.3f %.3f) %-20s %.4g %.4g\n", m.jnt_name[j].c_str(),
                joint_type_name(m.jnt_type[j]), m.body_name[m.jnt_body[j]].c_str(), m.jnt_axis[j][0], m.jnt_axis[j][1],
                m.jnt_axis[j][2], range, m.dof_damping[dof], m.dof_armature[dof]);
  }
  std::printf("\nactuators (name, joint, kp, kd, effort limit, ctrl range):\n");
  for (int u = 0; u < m.nu; ++u)
    std::printf("  %-24s %-24s %8.4g %8.4g %8.4g [%.4f, %.4f]\n", m.actuator_name[u].c_str(),
                m.jnt_name[m.actuator_jnt[u]].c_str(), m.actuator_kp[u], m.actuator_kd[u], m.actuator_effort_limit[u],
                m.actuator_ctrlrange[u][0], m.actuator_ctrlrange[u][1]);
  if (m.ncoupling > 0) {
    std::printf("\ncouplings (%s):\n", "lower <= a q_follower + b q_leader <= upper");
    for (int c = 0; c < m.ncoupling; ++c)
      std::printf("  %-24s %-24s a %.3g b %.3g [%.4g, %.4g]\n", m.jnt_name[m.dof_jnt[m.coupling_follower_dof[c]]].c_str(),
                  m.jnt_name[m.dof_jnt[m.coupling_leader_dof[c]]].c_str(), m.coupling_follower_coef[c],
                  m.coupling_leader_coef[c], m.coupling_lower[c], m.coupling_upper[c]);
  }
  std::printf("\ngeoms (name, type, body, size):\n");
  for (int gi = 0; gi < m.ngeom; ++gi) {
    const GeomSpec g = m.geom_spec(gi);
    std::printf("  %-24s %-10s %-24s (%.4f %.4f %.4f)%s\n", g.name.c_str(), geom_type_name(g.type),
                m.body_name[g.body].c_str(), g.size[0], g.size[1], g.size[2],
                g.mesh >= 0 ? ("  mesh " + m.meshes[g.mesh].file).c_str() : "");
  }
  return 0;
}

}  // namespace safehands::tools
