# collision: contact detection (FCL, libccd and our own primitives): the contact model, the
# narrow phase, the collision stage, and the contact state. Depends on engine and FCL.
find_package(fcl REQUIRED)
add_library(safehands_collision
  contact_model.cpp
  contact_data.cpp
  narrowphase.cpp
  collide.cpp)
target_include_directories(safehands_collision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(safehands_collision PUBLIC safehands_engine fcl)
