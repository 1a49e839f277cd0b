# collision: contacts (FCL, libccd and our own primitives) and the constraint solver, plus the
# full physics step that runs them between the engine's stages. Depends on engine and FCL.
find_package(fcl REQUIRED)
add_library(safehands_collision
  contact_model.cpp
  contact_data.cpp
  narrowphase.cpp
  collide.cpp
  constraint_solver.cpp
  step.cpp)
target_include_directories(safehands_collision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(safehands_collision PUBLIC safehands_engine fcl)
