// The safehands Python module (pybind11): the batched task environments as numpy views of their
// buffers, and a trained run's policy. python/safehands/__init__.py wraps it with make() and
// load_policy(); docs/python.md is the user's page.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <stdexcept>
#include <string>

#include "engine/parallel.hpp"
#include "tasks/vec_env.hpp"
#include "tools/run_config.hpp"
#include "tools/run_policy.hpp"

namespace py = pybind11;

namespace safehands {
namespace {

// A read-only numpy view of a float buffer the env owns; `owner` keeps the env alive.
py::array_t<float> view(std::vector<float>& buffer, std::vector<py::ssize_t> shape, py::handle owner) {
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t s = sizeof(float);
  for (size_t i = shape.size(); i-- > 0;) strides[i] = s, s *= shape[i];
  py::array_t<float> a(shape, strides, buffer.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array_t<bool> bool_copy(const std::vector<std::uint8_t>& flags) {
  py::array_t<bool> out(py::ssize_t(flags.size()));
  auto o = out.mutable_unchecked<1>();
  for (size_t i = 0; i < flags.size(); ++i) o(py::ssize_t(i)) = flags[i] != 0;
  return out;
}

// An env config from keyword arguments with the run config's names (env.* keys without the
// prefix): reward, cost, substeps. Unknown keys raise with the valid ones.
EnvConfig env_config(const std::string& task, int num_envs, std::uint64_t seed, const py::dict& config) {
  task_from_name(task);  // an unknown task raises here, with the valid names
  tools::RunConfig rc = tools::default_config(task, "macpao");
  for (auto item : config) {
    const std::string key = py::str(item.first);
    const std::string value = py::str(item.second);
    if (key != "reward" && key != "cost" && key != "substeps")
      throw py::value_error("unknown config key '" + key + "' (valid: reward, cost, substeps)");
    tools::set_key(rc, "env." + key, value, "make()");
  }
  EnvConfig c = rc.env_config();
  c.num_envs = num_envs;
  c.seed = seed;
  return c;
}

class PyEnv {
 public:
  PyEnv(const std::string& task, int num_envs, std::uint64_t seed, int threads, const py::dict& config)
      : task_(task) {
    if (num_envs < 1) throw py::value_error("num_envs must be >= 1, got " + std::to_string(num_envs));
    if (threads > 0) set_engine_threads(threads);
    env_ = make_env(task_from_name(task), env_config(task, num_envs, seed, config));
  }
  VecEnv& env() { return *env_; }
  const std::string& task() const { return task_; }

  void reset(py::object seed) {
    if (!seed.is_none()) env_->reseed(seed.cast<std::uint64_t>());
    py::gil_scoped_release release;
    env_->reset_all();
  }

  void step(py::array actions) {
    const py::ssize_t n = env_->num_envs(), a = env_->act_dim();
    if (actions.ndim() != 3 || actions.shape(0) != n || actions.shape(1) != 2 || actions.shape(2) != a)
      throw py::value_error("actions must have shape (" + std::to_string(n) + ", 2, " + std::to_string(a) + "), got " +
                            shape_text(actions));
    // C-contiguous float32 is used in place; anything else is converted once
    py::array_t<float, py::array::c_style | py::array::forcecast> in = actions;
    const float* data = in.data();
    py::gil_scoped_release release;
    env_->step(std::span<const float>(data, size_t(n * 2 * a)));
  }

 private:
  static std::string shape_text(const py::array& a) {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
  }
  std::string task_;
  std::unique_ptr<VecEnv> env_;
};

}  // namespace
}  // namespace safehands

PYBIND11_MODULE(_core, m) {
  using namespace safehands;
  m.doc() = "safehands' C++ core: batched bimanual Shadow Hand tasks and trained policies";

  py::class_<PyEnv>(m, "VecEnv")
      .def(py::init<const std::string&, int, std::uint64_t, int, py::dict>(), py::arg("task"), py::arg("num_envs"),
           py::arg("seed"), py::arg("threads"), py::arg("config"))
      .def("reset", &PyEnv::reset, py::arg("seed") = py::none())
      .def("step", &PyEnv::step, py::arg("actions"))
      .def_property_readonly("task", &PyEnv::task)
      .def_property_readonly("num_envs", [](PyEnv& e) { return e.env().num_envs(); })
      .def_property_readonly("obs_dim", [](PyEnv& e) { return e.env().obs_dim(); })
      .def_property_readonly("state_dim", [](PyEnv& e) { return e.env().state_dim(); })
      .def_property_readonly("act_dim", [](PyEnv& e) { return e.env().act_dim(); })
      .def_property_readonly("max_episode_steps", [](PyEnv& e) { return e.env().max_episode_steps(); })
      .def_property_readonly("obs",
                             [](py::object self) {
                               VecEnv& e = self.cast<PyEnv&>().env();
                               return view(e.obs, {e.num_envs(), 2, e.obs_dim()}, self);
                             })
      .def_property_readonly("state",
                             [](py::object self) {
                               VecEnv& e = self.cast<PyEnv&>().env();
                               return view(e.state, {e.num_envs(), e.state_dim()}, self);
                             })
      .def_property_readonly("reward",
                             [](py::object self) {
                               VecEnv& e = self.cast<PyEnv&>().env();
                               return view(e.reward, {e.num_envs()}, self);
                             })
      .def_property_readonly("cost",
                             [](py::object self) {
                               VecEnv& e = self.cast<PyEnv&>().env();
                               return view(e.cost, {e.num_envs(), 2}, self);
                             })
      .def_property_readonly("final_obs",
                             [](py::object self) {
                               VecEnv& e = self.cast<PyEnv&>().env();
                               return view(e.final_obs, {e.num_envs(), 2, e.obs_dim()}, self);
                             })
      .def_property_readonly("final_state",
                             [](py::object self) {
                               VecEnv& e = self.cast<PyEnv&>().env();
                               return view(e.final_state, {e.num_envs(), e.state_dim()}, self);
                             })
      .def_property_readonly("terminated", [](PyEnv& e) { return bool_copy(e.env().terminated); })
      .def_property_readonly("truncated", [](PyEnv& e) { return bool_copy(e.env().truncated); })
      .def_property_readonly("success", [](PyEnv& e) { return bool_copy(e.env().success); })
      .def_property_readonly("final_success", [](PyEnv& e) { return bool_copy(e.env().final_success); })
      .def_property_readonly("nan_actions", [](PyEnv& e) { return e.env().nan_actions; })
      .def_property_readonly("physics_faults", [](PyEnv& e) { return e.env().physics_faults; });

  py::class_<tools::RunPolicy>(m, "Policy")
      .def_property_readonly("task", [](const tools::RunPolicy& p) { return p.config.task; })
      .def_property_readonly("algorithm", [](const tools::RunPolicy& p) { return p.config.algo; })
      .def_property_readonly("iteration", [](const tools::RunPolicy& p) { return p.iteration; })
      .def_property_readonly("checkpoint", [](const tools::RunPolicy& p) { return p.checkpoint; })
      .def_property_readonly("obs_dim", [](const tools::RunPolicy& p) { return p.obs_dim; })
      .def_property_readonly("act_dim", [](const tools::RunPolicy& p) { return p.act_dim; })
      .def(
          "__call__",
          [](tools::RunPolicy& p, py::array obs) {
            if (obs.ndim() != 3 || obs.shape(1) != 2 || obs.shape(2) != p.obs_dim)
              throw py::value_error("observations must have shape (n, 2, " + std::to_string(p.obs_dim) + ")");
            py::array_t<float, py::array::c_style | py::array::forcecast> in = obs;
            const int n = int(in.shape(0));
            py::array_t<float> out({py::ssize_t(n), py::ssize_t(2), py::ssize_t(p.act_dim)});
            const float* src = in.data();
            float* dst = out.mutable_data();
            {
              py::gil_scoped_release release;
              tools::mean_actions(p, src, n, dst);
            }
            return out;
          },
          py::arg("obs"));

  m.def(
      "load_policy",
      [](const std::string& run_dir, const std::string& checkpoint) { return tools::load_run_policy(run_dir, checkpoint); },
      py::arg("run_dir"), py::arg("checkpoint") = "best");
  m.def("tasks", [] { return std::vector<std::string>{"hand_over", "close_door", "open_pen_cap", "close_pen_cap"}; });
  py::register_exception<std::invalid_argument>(m, "ConfigError", PyExc_ValueError);
}
