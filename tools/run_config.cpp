#include "tools/run_config.hpp"

#include "common/archive.hpp"
#include "robots/paths.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

namespace safehands::tools {

EnvConfig RunConfig::env_config() const {
  EnvConfig e = env;
  e.seed = seed;
  return e;
}

rl::TrainConfig RunConfig::train_config() const {
  rl::TrainConfig t = train;
  t.algorithm = rl::algorithm_from_name(algo);
  t.seed = seed;
  return t;
}

std::string ConfigKey::allowed() const {
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof(b), "%g", v);
    return std::string(b);
  };
  if (kind == "integer") return "an integer in [" + num(min) + ", " + num(max) + "]";
  if (kind == "number") return "a number in [" + num(min) + ", " + num(max) + "]";
  if (kind == "bool") return "true or false";
  std::string s = "one of ";
  for (size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
  return s;
}

namespace {

// shortest text that reads back to the same value of the field's type
template <class T>
std::string format_number(T v) {
  char b[40];
  std::snprintf(b, sizeof(b), sizeof(T) == 4 ? "%.7g" : "%.15g", double(v));
  return b;
}

// Builders: `access` is a captureless lambda giving the field of a RunConfig.
template <class T, class Access>
ConfigKey integer_key(std::string name, std::string doc, double lo, double hi, Access access) {
  ConfigKey k{std::move(name), std::move(doc), "integer", lo, hi, {}, {}, {}};
  k.set = [lo, hi, access](RunConfig& c, const std::string& text) {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || errno != 0 || double(v) < lo || double(v) > hi)
      throw std::invalid_argument("");
    access(c) = static_cast<T>(v);
  };
  k.get = [access](const RunConfig& c) { return std::to_string(access(const_cast<RunConfig&>(c))); };
  return k;
}

template <class T, class Access>
ConfigKey number_key(std::string name, std::string doc, double lo, double hi, Access access) {
  ConfigKey k{std::move(name), std::move(doc), "number", lo, hi, {}, {}, {}};
  k.set = [lo, hi, access](RunConfig& c, const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) throw std::invalid_argument("");
    access(c) = static_cast<T>(v);
  };
  k.get = [access](const RunConfig& c) { return format_number(access(const_cast<RunConfig&>(c))); };
  return k;
}

template <class Access>
ConfigKey bool_key(std::string name, std::string doc, Access access) {
  ConfigKey k{std::move(name), std::move(doc), "bool", 0, 0, {}, {}, {}};
  k.set = [access](RunConfig& c, const std::string& text) {
    if (text == "true" || text == "yes" || text == "on") access(c) = true;
    else if (text == "false" || text == "no" || text == "off") access(c) = false;
    else throw std::invalid_argument("");
  };
  k.get = [access](const RunConfig& c) { return std::string(access(const_cast<RunConfig&>(c)) ? "true" : "false"); };
  return k;
}

template <class Access>
ConfigKey choice_key(std::string name, std::string doc, std::vector<std::string> choices, Access access) {
  ConfigKey k{std::move(name), std::move(doc), "choice", 0, 0, choices, {}, {}};
  k.set = [choices, access](RunConfig& c, const std::string& text) {
    if (std::find(choices.begin(), choices.end(), text) == choices.end()) throw std::invalid_argument("");
    access(c) = text;
  };
  k.get = [access](const RunConfig& c) { return access(const_cast<RunConfig&>(c)); };
  return k;
}

// A choice stored as an enum: `parse` and `print` are the enum's own name functions.
template <class E, class Access>
ConfigKey enum_key(std::string name, std::string doc, std::vector<std::string> choices,
                   E (*parse)(const std::string&), const char* (*print)(E), Access access) {
  ConfigKey k{std::move(name), std::move(doc), "choice", 0, 0, choices, {}, {}};
  k.set = [choices, parse, access](RunConfig& c, const std::string& text) {
    if (std::find(choices.begin(), choices.end(), text) == choices.end()) throw std::invalid_argument("");
    access(c) = parse(text);
  };
  k.get = [print, access](const RunConfig& c) { return std::string(print(access(const_cast<RunConfig&>(c)))); };
  return k;
}

std::vector<ConfigKey> build_keys() {
  using C = RunConfig;
  std::vector<ConfigKey> k;
  // the run
  k.push_back(choice_key("task", "the task (docs/design.md §5)",
                         {"hand_over", "close_door", "open_pen_cap", "close_pen_cap"},
                         [](C& c) -> std::string& { return c.task; }));
  k.push_back(choice_key("algo", "the learner (docs/design.md §6)", {"macpao", "mappo_l", "macpo", "happo"},
                         [](C& c) -> std::string& { return c.algo; }));
  k.push_back(integer_key<std::uint64_t>("seed", "seeds the env resets, the initial weights and the action noise", 0,
                                         4294967295.0, [](C& c) -> std::uint64_t& { return c.seed; }));
  k.push_back(integer_key<int>("threads", "worker threads for physics and GEMMs (0: every core)", 0, 1024,
                               [](C& c) -> int& { return c.threads; }));
  k.push_back(integer_key<int>("iterations", "training iterations (one rollout and one update each)", 1, 1e9,
                               [](C& c) -> int& { return c.iterations; }));
  k.push_back(integer_key<int>("checkpoint_every", "iterations between numbered checkpoints (0: only latest and best)",
                               0, 1e9, [](C& c) -> int& { return c.checkpoint_every; }));
  k.push_back(number_key<double>("status_seconds", "seconds between console status lines", 0, 3600,
                                 [](C& c) -> double& { return c.status_seconds; }));
  // the env
  k.push_back(integer_key<int>("env.num_envs", "parallel environments", 1, 65536,
                               [](C& c) -> int& { return c.env.num_envs; }));
  k.push_back(integer_key<int>("env.substeps", "physics steps of 1/120 s per action: 2 (60 Hz control) or 6 (20 Hz)", 1,
                               12, [](C& c) -> int& { return c.env.substeps; }));
  k.push_back(enum_key("env.reward", "reward formula: the reference code's or the paper's", {"reference", "paper"},
                       reward_kind_from_name, reward_kind_name, [](C& c) -> RewardKind& { return c.env.reward; }));
  k.push_back(enum_key("env.cost", "cost: the paper's state-based per-agent costs or the code's action thresholds",
                       {"paper", "reference"}, cost_kind_from_name, cost_kind_name,
                       [](C& c) -> CostKind& { return c.env.cost; }));
  // the learner
  k.push_back(enum_key("train.macpao_mode", "MACPAO as the paper writes it (eqs. 5-6) or as its code runs",
                       {"paper", "code"}, rl::macpao_mode_from_name, rl::macpao_mode_name,
                       [](C& c) -> rl::MacpaoMode& { return c.train.macpao_mode; }));
  k.push_back(enum_key("train.agent_order",
                       "MACPAO's update order: by mean reward advantage (the reference) or a random permutation",
                       {"advantage", "random"}, rl::agent_order_from_name, rl::agent_order_name,
                       [](C& c) -> rl::AgentOrder& { return c.train.agent_order; }));
  k.push_back(bool_key("train.proper_time_limits",
                       "bootstrap episodes cut by their time limit from V(final state) (false: terminal, as the reference)",
                       [](C& c) -> bool& { return c.train.proper_time_limits; }));
  k.push_back(number_key<float>("train.cost_advantage_std_floor",
                                "the cost advantage is divided by max(batch std, this), in cost-steps (0: by the std)", 0,
                                1e9, [](C& c) -> float& { return c.train.cost_advantage_std_floor; }));
  k.push_back(integer_key<int>("train.rollout", "T, steps per env per iteration (the reference's episode_length)", 1,
                               100000, [](C& c) -> int& { return c.train.rollout; }));
  k.push_back(integer_key<int>("train.ppo_epochs", "passes over the rollout per agent", 1, 1000,
                               [](C& c) -> int& { return c.train.ppo_epochs; }));
  k.push_back(number_key<float>("train.gamma", "discount", 0, 1, [](C& c) -> float& { return c.train.gamma; }));
  k.push_back(number_key<float>("train.gae_lambda", "GAE lambda", 0, 1, [](C& c) -> float& { return c.train.gae_lambda; }));
  k.push_back(number_key<float>("train.clip", "PPO clip range eps (policy)", 0, 10, [](C& c) -> float& { return c.train.clip; }));
  k.push_back(number_key<float>("train.entropy_coef", "entropy bonus", 0, 10,
                                [](C& c) -> float& { return c.train.entropy_coef; }));
  k.push_back(number_key<float>("train.cost_limit", "d, the allowed episode cost per agent", 0, 1e9,
                                [](C& c) -> float& { return c.train.cost_limit; }));
  k.push_back(enum_key("train.lambda_rule",
                       "how lambda moves: reference (SGD after every actor step), adam or pid (once per iteration on J_c - d)",
                       {"reference", "adam", "pid"}, rl::lambda_rule_from_name, rl::lambda_rule_name,
                       [](C& c) -> rl::LambdaRule& { return c.train.lambda_rule; }));
  k.push_back(number_key<float>("train.lambda_lr", "step size of the Lagrange multipliers", 0, 1e3,
                                [](C& c) -> float& { return c.train.lambda_lr; }));
  k.push_back(number_key<float>("train.lambda_init", "initial Lagrange multiplier", 0, 1e6,
                                [](C& c) -> float& { return c.train.lambda_init; }));
  k.push_back(number_key<double>("train.lambda_pid.kp", "PID rule: gain on the smoothed error J_c - d", 0, 1e3,
                                 [](C& c) -> double& { return c.train.lambda_pid.kp; }));
  k.push_back(number_key<double>("train.lambda_pid.ki", "PID rule: gain of the integral of J_c - d", 0, 1e3,
                                 [](C& c) -> double& { return c.train.lambda_pid.ki; }));
  k.push_back(number_key<double>("train.lambda_pid.kd", "PID rule: gain on the rise of the smoothed cost", 0, 1e3,
                                 [](C& c) -> double& { return c.train.lambda_pid.kd; }));
  k.push_back(number_key<double>("train.lambda_pid.ema_alpha",
                                 "PID rule: weight of the past in the averages of the error and the cost", 0, 0.9999,
                                 [](C& c) -> double& { return c.train.lambda_pid.ema_alpha; }));
  k.push_back(integer_key<int>("train.lambda_pid.delay", "PID rule: iterations over which the cost's rise is measured",
                               1, rl::kMaxPidDelay, [](C& c) -> int& { return c.train.lambda_pid.delay; }));
  k.push_back(number_key<float>("train.kl_threshold", "MACPO: trust region delta (KL)", 1e-9, 10,
                                [](C& c) -> float& { return c.train.kl_threshold; }));
  k.push_back(number_key<float>("train.cpo_fraction", "MACPO: first line-search step", 1e-6, 1,
                                [](C& c) -> float& { return c.train.cpo_fraction; }));
  k.push_back(integer_key<int>("train.line_search_steps", "MACPO: backtracking steps", 1, 100,
                               [](C& c) -> int& { return c.train.line_search_steps; }));
  k.push_back(integer_key<int>("train.cg_iterations", "MACPO: conjugate-gradient iterations", 1, 1000,
                               [](C& c) -> int& { return c.train.cg_iterations; }));
  // the networks
  k.push_back(integer_key<int>("network.hidden", "hidden width (the reference: 512; the CPU default: 128)", 1, 16384,
                               [](C& c) -> int& { return c.train.network.hidden; }));
  k.push_back(integer_key<int>("network.blocks", "Linear-ELU-LayerNorm blocks (the reference: 3)", 1, 64,
                               [](C& c) -> int& { return c.train.network.blocks; }));
  k.push_back(integer_key<int>("network.max_batch",
                               "samples per network pass: larger batches run in passes of this many, their gradients "
                               "summed (memory per env stays bounded)",
                               1, 1 << 24, [](C& c) -> int& { return c.train.network.max_batch; }));
  k.push_back(bool_key("network.feature_norm", "LayerNorm on the inputs",
                       [](C& c) -> bool& { return c.train.network.feature_norm; }));
  k.push_back(number_key<float>("network.actor_lr", "actor Adam step size", 0, 1,
                                [](C& c) -> float& { return c.train.network.actor_lr; }));
  k.push_back(number_key<float>("network.critic_lr", "reward and cost critics' Adam step size", 0, 1,
                                [](C& c) -> float& { return c.train.network.critic_lr; }));
  k.push_back(number_key<float>("network.adam_eps", "Adam epsilon (> 0: at 0 a parameter without gradient divides 0 by 0)", 1e-12, 1,
                                [](C& c) -> float& { return c.train.network.adam_eps; }));
  k.push_back(number_key<float>("network.max_grad_norm", "global gradient-norm clip per network", 0, 1e9,
                                [](C& c) -> float& { return c.train.network.max_grad_norm; }));
  k.push_back(number_key<float>("network.value_clip", "value clip range", 0, 1e9,
                                [](C& c) -> float& { return c.train.network.value_clip; }));
  k.push_back(number_key<float>("network.huber_delta", "Huber threshold of the value loss", 0, 1e9,
                                [](C& c) -> float& { return c.train.network.huber_delta; }));
  k.push_back(enum_key("network.gemm",
                       "the networks' matrix products: oneDNN's matmul in float, or with bfloat16 operands "
                       "(float accumulation; docs/design.md §6.9), or Eigen's GEMM",
                       {"onednn", "onednn_bf16", "eigen"}, rl::gemm_backend_from_name, rl::gemm_backend_name,
                       [](C& c) -> rl::GemmBackend& { return c.train.network.gemm; }));
  k.push_back(bool_key("network.reference_huber", "the reference's Huber (zero below -delta; docs/design.md §6.2)",
                       [](C& c) -> bool& { return c.train.network.reference_huber; }));
  return k;
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// A node written with an explicit tag (!!str, !custom): configs are plain keys and values.
void refuse_tag(const YAML::Node& n, const std::string& where) {
  if (n.Tag() != "?" && n.Tag() != "!" && !n.Tag().empty())
    throw std::invalid_argument(where + ": tag '" + n.Tag() + "' is not allowed in a config (plain values only)");
}

void walk(RunConfig& c, const YAML::Node& node, const std::string& prefix, const std::string& file) {
  std::map<std::string, int> seen;  // key -> line
  for (const auto& kv : node) {
    const int line = kv.first.Mark().line + 1;
    const std::string where = file + ":" + std::to_string(line);
    refuse_tag(kv.first, where);
    refuse_tag(kv.second, where);
    if (!kv.first.IsScalar()) throw std::invalid_argument(where + ": a key must be a plain name, not a list or a map");
    const std::string key = prefix + kv.first.Scalar();
    if (const auto [it, fresh] = seen.emplace(key, line); !fresh)
      throw std::invalid_argument(where + ": key '" + key + "' is set twice (first at line " +
                                  std::to_string(it->second) + ")");
    if (kv.second.IsMap()) walk(c, kv.second, key + ".", file);
    else if (kv.second.IsScalar()) set_key(c, key, kv.second.Scalar(), where);
    else throw std::invalid_argument(where + ": key '" + key + "' needs a single value");
  }
}

}  // namespace

const std::vector<ConfigKey>& config_keys() {
  static const std::vector<ConfigKey> keys = build_keys();
  return keys;
}

void set_key(RunConfig& c, const std::string& key, const std::string& value, const std::string& where) {
  const auto& keys = config_keys();
  const auto it = std::find_if(keys.begin(), keys.end(), [&](const ConfigKey& k) { return k.name == key; });
  if (it == keys.end()) {
    // each key's distance once (a long unknown key costs its length times each name's)
    constexpr size_t kShown = 80;  // characters of an unknown key quoted back
    const std::string compared = key.substr(0, 4 * kShown);
    std::vector<std::pair<size_t, const ConfigKey*>> sorted;
    for (const ConfigKey& k : keys) sorted.emplace_back(edit_distance(compared, k.name), &k);
    std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::string list;
    for (const auto& [d, k] : sorted) list += (list.empty() ? "" : ", ") + k->name;
    const std::string shown = key.size() > kShown ? key.substr(0, kShown) + "..." : key;
    throw std::invalid_argument(where + ": unknown key '" + shown + "'; valid keys, nearest first: " + list);
  }
  try {
    it->set(c, value);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument(where + ": key '" + key + "' must be " + it->allowed() + ", got '" + value + "'");
  }
}

void apply_override(RunConfig& c, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("--set '" + assignment + "': expected key=value (for example train.clip=0.2)");
  set_key(c, assignment.substr(0, eq), assignment.substr(eq + 1), "--set " + assignment);
}

namespace {
// Counts a text's documents through yaml-cpp's event parser, stopping at the second: yaml-cpp
// 0.7's LoadAll loops for ever, allocating, on text it cannot read after a first document (its
// issue 1319, fixed after 0.7; found by tests/fuzz/config_fuzz.cpp).
class DocumentCounter : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { marks.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
  std::vector<YAML::Mark> marks;
};
}  // namespace

void apply_yaml_text(RunConfig& c, const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    while (counter.marks.size() < 2 && parser.HandleNextDocument(counter)) {
    }
    if (counter.marks.size() > 1)
      throw std::invalid_argument(name + ":" + std::to_string(counter.marks[1].line + 1) +
                                  ": a second YAML document, or text after the first that is not YAML; a config file "
                                  "holds one document");
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(name + ":" + std::to_string(e.mark.line + 1) + ": malformed YAML: " + e.msg);
  }
  if (root.IsNull()) return;  // an empty file sets nothing
  refuse_tag(root, name + ":" + std::to_string(root.Mark().line + 1));
  if (!root.IsMap()) throw std::invalid_argument(name + ": expected a map of keys at the top level");
  walk(c, root, "", name);
}

void apply_yaml_file(RunConfig& c, const std::string& path) {
  constexpr std::uintmax_t kMaxConfigBytes = 1 << 20;  // a config is a short YAML file
  std::string text;
  try {
    text = read_regular_file(path, kMaxConfigBytes, "a YAML config");
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  apply_yaml_text(c, text, path);
}

std::string to_yaml(const RunConfig& c) {
  std::ostringstream out;
  std::string section;
  for (const ConfigKey& k : config_keys()) {
    const size_t dot = k.name.find('.');
    const std::string sec = dot == std::string::npos ? "" : k.name.substr(0, dot);
    const std::string leaf = dot == std::string::npos ? k.name : k.name.substr(dot + 1);
    if (sec != section) {
      out << sec << ":\n";
      section = sec;
    }
    out << (sec.empty() ? "" : "  ") << leaf << ": " << k.get(c) << "  # " << k.doc << "\n";
  }
  return out.str();
}


RunConfig default_config(const std::string& task, const std::string& algo) {
  RunConfig c;
  set_key(c, "task", task, "--task");
  set_key(c, "algo", algo, "--algo");
  apply_yaml_file(c, configs_dir() + "/algos/" + algo + ".yaml");
  apply_yaml_file(c, configs_dir() + "/tasks/" + task + ".yaml");
  if (c.task != task || c.algo != algo)
    throw std::invalid_argument("configs/: a task or algorithm file must not set 'task' or 'algo'");
  return c;
}

}  // namespace safehands::tools
