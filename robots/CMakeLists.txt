# robots: URDF (urdfdom) and mesh loading into the engine's ModelBuilder; robot model files.
find_library(URDFDOM_MODEL_LIBRARY urdfdom_model REQUIRED)
find_library(CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
find_package(tinyxml2 REQUIRED)
add_library(safehands_robots urdf_loader.cpp mesh_loader.cpp mjcf_export.cpp two_hand_scene.cpp
  capsule_grasp_scene.cpp)
target_compile_definitions(safehands_robots PRIVATE SAFEHANDS_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
target_link_libraries(safehands_robots
  PUBLIC safehands_engine
  PRIVATE ${URDFDOM_MODEL_LIBRARY} ${CONSOLE_BRIDGE_LIBRARY} tinyxml2::tinyxml2)
