# rl: the safe multi-agent learners, written with Eigen and oneDNN (networks, Adam, Gaussian policy, GAE,
# value normaliser), the four algorithms, checkpoints and evaluation. Depends on Eigen and the
# engine's header-only archive (common/archive.hpp), the one binary format of the project; and OpenMP.
find_package(dnnl CONFIG)
if(NOT dnnl_FOUND)
  message(FATAL_ERROR "oneDNN (Debian's libdnnl-dev) was not found: the learner's GEMMs run on it. "
                      "tools/setup.sh installs it; or apt-get install libdnnl-dev")
endif()
add_library(safehands_rl gemm.cpp mlp.cpp rollout_buffer.cpp agent.cpp trainer.cpp update_common.cpp lagrange.cpp communicator.cpp
  happo.cpp mappo_lagrangian.cpp macpao.cpp macpo.cpp checkpoint.cpp evaluate.cpp finite_check.cpp)
target_include_directories(safehands_rl PUBLIC ${PROJECT_SOURCE_DIR})
# OpenMP lets Eigen split the learner's GEMMs over the cores (results depend on the thread count,
# as Eigen's blocking does; a run is deterministic for a given seed and thread count).
target_link_libraries(safehands_rl PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE DNNL::dnnl)

# Data-parallel training over MPI ranks (mpirun -np R safehands train): OpenMPI from Debian
# (libopenmpi-dev), which tools/setup.sh installs. Without it the build is single-process only.
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_sources(safehands_rl PRIVATE mpi_communicator.cpp)
  target_link_libraries(safehands_rl PUBLIC MPI::MPI_CXX)
  target_compile_definitions(safehands_rl PUBLIC SAFEHANDS_HAVE_MPI=1)
else()
  message(WARNING "MPI (Debian's libopenmpi-dev) was not found: safehands train runs in one process only "
                  "(tools/setup.sh installs it)")
endif()
