# tasks: the four task scenes and their vectorized environments. Depends on robots (URDF) and
# constraint (the physics step).
add_library(safehands_tasks scenes.cpp vec_env.cpp hand_observation.cpp hand_over.cpp floating_hands.cpp
  close_door.cpp pen_cap.cpp layout.cpp)
target_include_directories(safehands_tasks PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(safehands_tasks PUBLIC safehands_robots safehands_constraint)
