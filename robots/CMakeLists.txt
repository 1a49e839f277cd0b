# robots: URDF (urdfdom) and mesh loading into the engine's ModelBuilder; robot model files.
find_library(URDFDOM_MODEL_LIBRARY urdfdom_model REQUIRED)
find_library(CONSOLE_BRIDGE_LIBRARY console_bridge REQUIRED)
find_package(tinyxml2 REQUIRED)
add_library(safehands_robots urdf_loader.cpp mesh_loader.cpp mjcf_export.cpp paths.cpp)
# the source tree: the last place models and configs are looked for (robots/paths.hpp)
target_compile_definitions(safehands_robots PRIVATE SAFEHANDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(safehands_robots
  PUBLIC safehands_engine
  PRIVATE ${URDFDOM_MODEL_LIBRARY} ${CONSOLE_BRIDGE_LIBRARY} tinyxml2::tinyxml2)
