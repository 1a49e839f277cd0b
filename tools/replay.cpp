#include "tools/replay.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "engine/algorithms.hpp"
#include "tools/renderer.hpp"
#include "tools/run_policy.hpp"
#include "tools/scene_view.hpp"

namespace safehands::tools {

namespace {

std::int32_t to_tenth_mm(double x) { return static_cast<std::int32_t>(std::lround(x * 1e4)); }
std::int16_t to_unit16(double x) { return static_cast<std::int16_t>(std::lround(std::clamp(x, -1.0, 1.0) * 32767)); }

// frame: every body's pose in env `e` (the kinematics the env last computed)
void record_frame(const VecEnv& env, int e, Replay& r) {
  const Model& m = env.scene().model;
  const auto& d = env.physics();
  for (int b = 0; b < m.nbody; ++b) {
    for (int k = 0; k < 3; ++k) r.positions.push_back(to_tenth_mm(d.xpos.get(e, 3 * b + k)));
    Eigen::Matrix3d R;
    for (int i = 0; i < 9; ++i) R(i / 3, i % 3) = d.xmat.get(e, 9 * b + i);
    Eigen::Quaterniond q(R);
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    for (double x : {q.w(), q.x(), q.y(), q.z()}) r.quaternions.push_back(to_unit16(x));
  }
  for (const Contact& c : env.contacts().contacts(e)) {
    if (!c.touching()) continue;
    for (int k = 0; k < 3; ++k) r.contact_positions.push_back(to_tenth_mm(c.pos[k]));
    for (int k = 0; k < 3; ++k) r.contact_normals.push_back(to_unit16(c.frame(k, 0)));
  }
  r.contact_offset.push_back(std::int32_t(r.contact_positions.size() / 3));
  ++r.frames;
}

std::string base64(const void* data, size_t n) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (size_t i = 0; i < n; i += 3) {
    const unsigned v = (unsigned(p[i]) << 16) | (i + 1 < n ? unsigned(p[i + 1]) << 8 : 0u) | (i + 2 < n ? p[i + 2] : 0u);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += i + 1 < n ? table[(v >> 6) & 63] : '=';
    out += i + 2 < n ? table[v & 63] : '=';
  }
  return out;
}

template <class T>
std::string base64(const std::vector<T>& v) {
  return base64(v.data(), v.size() * sizeof(T));
}

float round4(double x) { return float(std::round(x * 1e4) / 1e4); }

void replace(std::string& s, const std::string& marker, std::string_view text) {
  const size_t at = s.find(marker);
  if (at == std::string::npos) throw std::logic_error("replay viewer: marker " + marker + " missing");
  s.replace(at, marker.size(), text);
}

}  // namespace

Replay record_replay(VecEnv& env, const ReplayPolicy& policy) {
  const Model& m = env.scene().model;
  const int n = env.num_envs();
  env.reset_all();
  // each env's episode frames, gathered separately, then laid out episode after episode
  std::vector<Replay> per_env(n);
  std::vector<char> running(n, 1);
  for (int e = 0; e < n; ++e) {
    per_env[e].bodies = m.nbody;
    per_env[e].contact_offset.push_back(0);
    per_env[e].episodes.resize(1);
    record_frame(env, e, per_env[e]);
  }
  std::vector<float> actions(size_t(n) * 2 * env.act_dim());
  for (int remaining = n; remaining > 0;) {
    policy(env, actions);
    env.step(actions);
    for (int e = 0; e < n; ++e) {
      if (!running[e]) continue;
      ReplayEpisode& ep = per_env[e].episodes[0];
      ep.reward.push_back(env.reward[e]);
      for (int a = 0; a < 2; ++a) ep.cost[a].push_back(env.cost[size_t(e) * 2 + a]);
      if (env.terminated[e] || env.truncated[e]) {
        ep.success = env.final_success[e] != 0;
        running[e] = 0;
        --remaining;
      } else {
        record_frame(env, e, per_env[e]);
      }
    }
  }
  Replay r;
  r.task = task_name(env.scene().task);
  r.bodies = m.nbody;
  r.control_hz = 1.0 / (m.opt.timestep * env.config().substeps);
  r.contact_offset.push_back(0);
  for (Replay& p : per_env) {
    ReplayEpisode ep = std::move(p.episodes[0]);
    ep.start = r.frames;
    ep.length = p.frames;
    const std::int32_t contact_base = r.contact_offset.back();
    r.positions.insert(r.positions.end(), p.positions.begin(), p.positions.end());
    r.quaternions.insert(r.quaternions.end(), p.quaternions.begin(), p.quaternions.end());
    r.contact_positions.insert(r.contact_positions.end(), p.contact_positions.begin(), p.contact_positions.end());
    r.contact_normals.insert(r.contact_normals.end(), p.contact_normals.begin(), p.contact_normals.end());
    for (size_t k = 1; k < p.contact_offset.size(); ++k) r.contact_offset.push_back(contact_base + p.contact_offset[k]);
    r.frames += p.frames;
    r.episodes.push_back(std::move(ep));
  }
  return r;
}

Replay record_episodes(const ReplaySource& o, int episodes, std::unique_ptr<VecEnv>& env) {
  const bool from_run = !o.run_dir.empty();
  if (from_run == !o.task.empty()) throw std::invalid_argument("give a run directory or a task, not both");
  if (from_run) {
    RunPolicy policy = load_run_policy(o.run_dir, o.checkpoint);
    EnvConfig ec = policy.config.env_config();
    ec.num_envs = episodes;
    ec.seed = policy.config.seed + 1000003;  // eval's envs, apart from training
    env = make_env(task_from_name(policy.config.task), ec);
    Replay r = record_replay(*env, [&](const VecEnv& e, std::vector<float>& actions) {
      mean_actions(policy, e.obs.data(), e.num_envs(), actions.data());
    });
    r.algorithm = policy.config.algo;
    r.checkpoint = o.checkpoint;
    r.iteration = policy.iteration;
    r.cost_limit = policy.config.train.cost_limit;
    return r;
  }
  if (o.policy != "zero" && o.policy != "random") throw std::invalid_argument("the policy must be zero or random");
  EnvConfig ec;
  ec.num_envs = episodes;
  ec.seed = o.seed;
  env = make_env(task_from_name(o.task), ec);
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<float> u(-1, 1);
  Replay r = record_replay(*env, [&](const VecEnv&, std::vector<float>& actions) {
    for (float& a : actions) a = o.policy == "zero" ? 0.0f : u(rng);
  });
  r.algorithm = o.policy + " policy";
  r.checkpoint = "-";
  return r;
}

Data<double> replay_frame(const Model& m, const Replay& r, int frame) {
  Data<double> d(m, 1);
  for (int b = 0; b < m.nbody; ++b) {
    const size_t at = size_t(frame) * r.bodies + b;
    for (int k = 0; k < 3; ++k) d.xpos.set(0, 3 * b + k, r.positions[3 * at + k] * 1e-4);
    const std::int16_t* q = &r.quaternions[4 * at];
    const Eigen::Quaterniond quat(q[0] / 32767.0, q[1] / 32767.0, q[2] / 32767.0, q[3] / 32767.0);
    const Eigen::Matrix3d R = quat.normalized().toRotationMatrix();
    for (int i = 0; i < 9; ++i) d.xmat.set(0, 9 * b + i, R(i / 3, i % 3));
  }
  return d;
}

std::string replay_html(const Model& m, const Replay& r) {
  nlohmann::json j;
  j["header"] = {{"task", r.task}, {"algorithm", r.algorithm}, {"checkpoint", r.checkpoint},
                 {"iteration", r.iteration}, {"cost_limit", r.cost_limit}, {"control_hz", r.control_hz}};
  j["bodies"] = r.bodies;
  j["frames"] = r.frames;
  nlohmann::json geoms = nlohmann::json::array(), meshes = nlohmann::json::array();
  for (int g = 0; g < m.ngeom; ++g) {
    const GeomSpec s = m.geom_spec(g);
    geoms.push_back({{"type", geom_type_name(s.type)}, {"body", s.body}, {"tag", s.tag},
                     {"pos", s.pos}, {"quat", s.quat}, {"size", s.size}, {"mesh", s.mesh}, {"color", geom_color(s)}});
  }
  for (const MeshData& mesh : m.meshes) {
    std::vector<float> v;
    std::vector<int> f;
    for (const Vec3d& p : mesh.vertices) v.insert(v.end(), {float(p[0]), float(p[1]), float(p[2])});
    for (const auto& t : mesh.faces) f.insert(f.end(), t.begin(), t.end());
    meshes.push_back({{"vertices", v}, {"faces", f}});
  }
  j["geoms"] = geoms;
  j["meshes"] = meshes;
  // the camera of `safehands render`, at the first frame's poses
  const Data<double> d = replay_frame(m, r, 0);
  const Camera cam = fit_camera(m, d, scene_view_direction(task_from_name(r.task)), 40);
  j["camera"] = {{"eye", cam.eye}, {"target", cam.target}, {"fov", cam.fov_deg}};
  nlohmann::json episodes = nlohmann::json::array();
  for (const ReplayEpisode& e : r.episodes) {
    std::vector<float> reward, c0, c1;
    double ret = 0;
    for (float x : e.reward) reward.push_back(round4(x)), ret += x;
    for (float x : e.cost[0]) c0.push_back(x);
    for (float x : e.cost[1]) c1.push_back(x);
    episodes.push_back({{"start", e.start}, {"length", e.length}, {"success", e.success}, {"return", round4(ret)},
                        {"reward", reward}, {"cost", {c0, c1}}});
  }
  j["episodes"] = episodes;
  j["positions"] = base64(r.positions);
  j["quaternions"] = base64(r.quaternions);
  j["contact_offset"] = base64(r.contact_offset);
  j["contact_positions"] = base64(r.contact_positions);
  j["contact_normals"] = base64(r.contact_normals);
  std::string page(replay_asset(ReplayAsset::kViewer));
  std::string json = j.dump();
  // inside a <script> element "</" must not appear
  for (size_t at = json.find("</"); at != std::string::npos; at = json.find("</", at + 2)) json.replace(at, 2, "<\\/");
  replace(page, "/*REPLAY_DATA*/", json);
  replace(page, "<!--ORBIT_CONTROLS-->", "<script>\n" + std::string(replay_asset(ReplayAsset::kOrbitControls)) + "\n</script>");
  replace(page, "<!--THREE_JS-->", "<!-- three.js r111 and its OrbitControls, from Debian's libjs-three:\n" +
                                       std::string(replay_asset(ReplayAsset::kThreeLicense)) + "\n-->\n<script>\n" +
                                       std::string(replay_asset(ReplayAsset::kThreeJs)) + "\n</script>");
  return page;
}

}  // namespace safehands::tools
