# engine: the batched articulated-body simulator. Depends on Eigen and OpenMP only.
add_library(safehands_engine
  model_builder.cpp
  data.cpp
  kinematics.cpp
  rnea.cpp
  crba.cpp
  ltdl.cpp
  aba.cpp
  smooth_dynamics.cpp
  integrate.cpp
  energy.cpp
  env_queries.cpp
  parallel.cpp)
target_include_directories(safehands_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(safehands_engine PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
