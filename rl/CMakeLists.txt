# rl: the safe multi-agent learners, written with Eigen and oneDNN (networks, Adam, Gaussian policy, GAE,
# value normaliser), the four algorithms, checkpoints and evaluation. Depends on Eigen and the
# engine's header-only archive (common/archive.hpp), the one binary format of the project; and OpenMP.
find_package(dnnl CONFIG)
if(NOT dnnl_FOUND)
  message(FATAL_ERROR "oneDNN (Debian's libdnnl-dev) was not found: the learner's GEMMs run on it. "
                      "tools/setup.sh installs it; or apt-get install libdnnl-dev")
endif()
add_library(safehands_rl gemm.cpp mlp.cpp rollout_buffer.cpp agent.cpp trainer.cpp update_common.cpp lagrange.cpp
  happo.cpp mappo_lagrangian.cpp macpao.cpp macpo.cpp checkpoint.cpp evaluate.cpp finite_check.cpp)
target_include_directories(safehands_rl PUBLIC ${PROJECT_SOURCE_DIR})
# OpenMP lets Eigen split the learner's GEMMs over the cores (results depend on the thread count,
# as Eigen's blocking does; a run is deterministic for a given seed and thread count).
target_link_libraries(safehands_rl PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE DNNL::dnnl)
