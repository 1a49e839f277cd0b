// The resolved configuration of a run and its key registry. Every setting a user can change
// is a dotted key ("train.clip", "network.hidden") with a type, a range or a list of choices,
// and a line of documentation; YAML files (configs/tasks/<task>.yaml, configs/algos/<algo>.yaml,
// --config FILE) and --set key=value go through the same registry, so a typo, a wrong type or
// an out-of-range value is an error naming the file and line (or the --set argument), the key,
// and what is allowed; an unknown key lists the valid ones, nearest first.
// Resolution order, later wins: built-in defaults, the algorithm's file, the task's file,
// --config files in order, --set in order.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "rl/trainer.hpp"
#include "tasks/vec_env.hpp"

namespace safehands::tools {

struct RunConfig {
  std::string task = "hand_over";  // hand_over, close_door, open_pen_cap, close_pen_cap
  std::string algo = "macpao";     // macpao, mappo_l, macpo, happo
  std::uint64_t seed = 1;
  int threads = 0;                 // 0: every core
  int iterations = 100;
  int checkpoint_every = 25;       // iterations between numbered checkpoints (0: none)
  double status_seconds = 5;       // console status line period
  EnvConfig env;                   // env.seed is `seed`
  rl::TrainConfig train;           // train.algorithm is `algo`, train.seed is `seed`

  // The configs the learner and the env get, with the shared fields filled in.
  EnvConfig env_config() const;
  rl::TrainConfig train_config() const;
};

struct ConfigKey {
  std::string name, doc;
  std::string kind;  // "integer", "number", "bool", "choice"
  double min = 0, max = 0;           // integer and number
  std::vector<std::string> choices;  // choice
  // parses `text` and stores it; throws std::invalid_argument saying what is allowed
  std::function<void(RunConfig&, const std::string& text)> set;
  std::function<std::string(const RunConfig&)> get;
  std::string allowed() const;  // "an integer in [1, 65536]", "one of happo, macpao"
};

const std::vector<ConfigKey>& config_keys();

// Sets one key from text; `where` names the source in errors ("configs/x.yaml:12", "--set").
// Throws std::invalid_argument.
void set_key(RunConfig& c, const std::string& key, const std::string& value, const std::string& where);
// Applies "key=value".
void apply_override(RunConfig& c, const std::string& assignment);
// Applies a YAML file of (nested) keys; throws std::invalid_argument naming file and line.
void apply_yaml_file(RunConfig& c, const std::string& path);
void apply_yaml_text(RunConfig& c, const std::string& text, const std::string& name);

// Every key and its value as YAML, nested by the dotted prefixes, each with its doc comment.
std::string to_yaml(const RunConfig& c);

// Defaults, then configs/algos/<algo>.yaml and configs/tasks/<task>.yaml for the given names.
RunConfig default_config(const std::string& task, const std::string& algo);

}  // namespace safehands::tools
