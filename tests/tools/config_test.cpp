// The run configuration: every task and algorithm file loads; the files set what they document;
// --set overrides; every kind of bad input is an error naming its source and what is allowed.
#include <gtest/gtest.h>

#include "tools/run_config.hpp"

namespace safehands::tools {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Config, EveryTaskAndAlgorithmFileLoads) {
  for (const char* task : {"hand_over", "close_door", "open_pen_cap", "close_pen_cap"})
    for (const char* algo : {"macpao", "mappo_l", "macpo", "happo"}) {
      const RunConfig c = default_config(task, algo);
      EXPECT_EQ(c.task, task);
      EXPECT_STREQ(rl::algorithm_name(c.train_config().algorithm), algo);
      EXPECT_EQ(c.train.cost_limit, 25.0f);
    }
  // the reference's per-algorithm differences (the reference's marl_cfg)
  EXPECT_EQ(default_config("hand_over", "happo").train.rollout, 75);
  EXPECT_EQ(default_config("hand_over", "happo").train.network.critic_lr, 5e-4f);
  EXPECT_EQ(default_config("hand_over", "macpao").train.rollout, 8);
  EXPECT_EQ(default_config("hand_over", "macpao").train.network.critic_lr, 5e-3f);
  EXPECT_EQ(default_config("open_pen_cap", "macpao").env.num_envs, 128);
  // the multiplier's default, and the reference preset that restores the reference's rule
  RunConfig m = default_config("close_door", "mappo_l");
  EXPECT_EQ(m.train.lambda_rule, rl::LambdaRule::kAdam);
  EXPECT_EQ(m.train.lambda_lr, 0.035f);
  apply_yaml_file(m, SAFEHANDS_SOURCE "/configs/presets/reference.yaml");
  EXPECT_EQ(m.train.lambda_rule, rl::LambdaRule::kReference);
  EXPECT_EQ(m.train.lambda_lr, 1e-5f);
  EXPECT_FALSE(m.train.proper_time_limits);
  EXPECT_EQ(m.train_config().network.hidden, 512);
}

TEST(Config, OverridesAndTheSharedSeed) {
  RunConfig c = default_config("close_door", "mappo_l");
  apply_override(c, "train.clip=0.1");
  apply_override(c, "network.hidden=64");
  apply_override(c, "network.feature_norm=false");
  apply_override(c, "env.cost=reference");
  apply_override(c, "seed=7");
  EXPECT_EQ(c.train.clip, 0.1f);
  EXPECT_EQ(c.train_config().network.hidden, 64);
  EXPECT_FALSE(c.train.network.feature_norm);
  EXPECT_EQ(c.env_config().cost, CostKind::kReference);
  EXPECT_EQ(c.env_config().seed, 7u);
  EXPECT_EQ(c.train_config().seed, 7u);
  apply_yaml_text(c, "train:\n  clip: 0.3\nenv:\n  num_envs: 12\n", "extra.yaml");
  EXPECT_EQ(c.train.clip, 0.3f);
  EXPECT_EQ(c.env.num_envs, 12);
}

TEST(Config, YamlRoundTripsEveryKey) {
  RunConfig c = default_config("hand_over", "macpo");
  apply_override(c, "train.lambda_lr=1.5e-7");
  apply_override(c, "status_seconds=0.25");
  const std::string text = to_yaml(c);
  RunConfig back;
  apply_yaml_text(back, text, "config.yaml");
  EXPECT_EQ(to_yaml(back), text);
  EXPECT_EQ(back.train.lambda_lr, 1.5e-7f);
  for (const ConfigKey& k : config_keys()) EXPECT_NE(text.find(k.doc), std::string::npos) << k.name;
}

TEST(Config, BadInputNamesTheSourceAndWhatIsAllowed) {
  RunConfig c;
  struct Case {
    std::function<void()> f;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      {[&] { apply_override(c, "train.gama=0.9"); }, {"--set train.gama=0.9", "unknown key 'train.gama'",
                                                      "nearest first: train.gamma,"}},
      {[&] { apply_override(c, "train.gamma=2"); }, {"train.gamma", "a number in [0, 1]", "got '2'"}},
      {[&] { apply_override(c, "network.hidden=abc"); }, {"an integer in [1, 16384]", "'abc'"}},
      {[&] { apply_override(c, "network.hidden=12.5"); }, {"an integer"}},
      {[&] { apply_override(c, "env.num_envs=0"); }, {"env.num_envs", "[1, 65536]"}},
      {[&] { apply_override(c, "algo=ppo"); }, {"one of macpao, mappo_l, macpo, happo", "'ppo'"}},
      {[&] { apply_override(c, "network.feature_norm=maybe"); }, {"true or false"}},
      {[&] { apply_override(c, "train.clip"); }, {"expected key=value"}},
      {[&] { apply_override(c, "train.clip=nan"); }, {"a number in"}},
      {[&] { apply_yaml_text(c, "train:\n  clip: 0.2\n  epochs: 3\n", "my.yaml"); }, {"my.yaml:3", "'train.epochs'"}},
      {[&] { apply_yaml_text(c, "train: [1, 2\n", "broken.yaml"); }, {"broken.yaml:", "malformed YAML"}},
      {[&] { apply_yaml_text(c, "train:\n  clip: [0.1, 0.2]\n", "list.yaml"); }, {"list.yaml:2", "a single value"}},
      {[&] { apply_yaml_text(c, "- 1\n- 2\n", "top.yaml"); }, {"top.yaml", "a map of keys"}},
      {[&] { apply_yaml_file(c, "/nonexistent/x.yaml"); }, {"/nonexistent/x.yaml", "cannot open"}},
      {[&] { apply_yaml_text(c, "train:\n  clip: 0.2\n  gamma: 0.9\n  clip: 0.3\n", "twice.yaml"); },
       {"twice.yaml:4", "'train.clip' is set twice (first at line 2)"}},
      {[&] { apply_yaml_text(c, "train:\n  clip: 0.2\ntrain:\n  gamma: 0.9\n", "twice.yaml"); },
       {"twice.yaml:3", "'train' is set twice"}},
      {[&] { apply_yaml_text(c, "seed: 1\n---\nseed: 2\n", "two.yaml"); }, {"two.yaml:2", "a second YAML document"}},
      // yaml-cpp 0.7's LoadAll loops for ever, allocating, on this (found by the config fuzz target)
      {[&] { apply_yaml_text(c, "seed: 1\n,\n", "comma.yaml"); }, {"comma.yaml:2", "malformed YAML"}},
      {[&] { apply_yaml_text(c, "? [a, b]\n: 1\n", "complex.yaml"); }, {"complex.yaml:1", "a key must be a plain name"}},
      {[&] { apply_override(c, std::string(100000, 'k') + "=1"); }, {"--set", "unknown key 'kkkk", "k...'"}},
      {[&] { apply_yaml_text(c, "seed: !big 1\n", "tag.yaml"); }, {"tag.yaml:1", "tag '!big' is not allowed"}},
      {[&] { apply_yaml_text(c, "seed: !!str 1\n", "tag.yaml"); }, {"tag.yaml:1", "is not allowed"}},
      {[&] { apply_yaml_file(c, "/dev/zero"); }, {"/dev/zero", "not a regular file"}},
      {[&] { default_config("hand_ovr", "macpao"); }, {"--task", "hand_over, close_door"}},
  };
  for (const Case& k : cases) {
    const std::string e = error_of(k.f);
    ASSERT_FALSE(e.empty());
    for (const std::string& part : k.expected) EXPECT_NE(e.find(part), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace safehands::tools
