# tools: the safehands command (train, eval, bench, render, info, simulate), its run records
# (configs, run directories, progress.csv, TensorBoard events, curves.png) and scripts.
find_package(PNG REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG QUIET)

add_library(safehands_renderer renderer.cpp curves.cpp)
target_include_directories(safehands_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(safehands_renderer PUBLIC safehands_engine PRIVATE safehands_collision PNG::PNG)

add_library(safehands_cli cli.cpp run_config.cpp run_dir.cpp progress.cpp tensorboard.cpp train_command.cpp
  eval_command.cpp bench_command.cpp info_command.cpp scene_commands.cpp build_info.cpp run_policy.cpp npz.cpp
  export_command.cpp replay.cpp replay_assets.cpp replay_command.cpp video.cpp)
# the replay page's inlined files (tools/replay_assets.cpp)
set(_three /usr/share/javascript/three/build/three.min.js)
set(_orbit /usr/share/javascript/three/examples/js/controls/OrbitControls.js)
set(_three_license /usr/share/doc/libjs-three/copyright)
foreach(_f ${_three} ${_orbit} ${_three_license})
  if(NOT EXISTS ${_f})
    message(FATAL_ERROR "${_f} not found: the replay viewer inlines three.js from Debian's libjs-three "
                        "(tools/setup.sh installs it)")
  endif()
endforeach()
set_source_files_properties(replay_assets.cpp PROPERTIES
  COMPILE_DEFINITIONS "SAFEHANDS_THREE_JS=\"${_three}\";SAFEHANDS_ORBIT_CONTROLS_JS=\"${_orbit}\";SAFEHANDS_THREE_LICENSE=\"${_three_license}\";SAFEHANDS_REPLAY_VIEWER=\"${CMAKE_CURRENT_SOURCE_DIR}/replay_viewer.html\""
  OBJECT_DEPENDS "${_three};${_orbit};${_three_license};${CMAKE_CURRENT_SOURCE_DIR}/replay_viewer.html")
target_include_directories(safehands_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(safehands_cli PUBLIC safehands_tasks safehands_rl safehands_renderer
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
if(TARGET CLI11::CLI11)
  target_link_libraries(safehands_cli PRIVATE CLI11::CLI11)
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _build_upper)
# the versions of the libraries the binary is built against, for --version and meta.json
set(_library_versions "")
foreach(_pkg fcl ccd urdfdom)
  execute_process(COMMAND pkg-config --modversion ${_pkg} OUTPUT_VARIABLE _v OUTPUT_STRIP_TRAILING_WHITESPACE
                  ERROR_QUIET)
  if(NOT _v)
    set(_v "unknown")
  endif()
  if(_pkg STREQUAL "ccd")
    set(_pkg "libccd")
  elseif(_pkg STREQUAL "fcl")
    set(_pkg "FCL")
  endif()
  list(APPEND _library_versions "${_pkg} ${_v}")
endforeach()
list(JOIN _library_versions ", " _library_versions)
get_directory_property(_compile_options DIRECTORY ${PROJECT_SOURCE_DIR} COMPILE_OPTIONS)
list(JOIN _compile_options " " _compile_options)
target_compile_definitions(safehands_cli PRIVATE
  SAFEHANDS_VERSION="${PROJECT_VERSION}"
  SAFEHANDS_LIBRARY_VERSIONS="${_library_versions}"
  SAFEHANDS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SAFEHANDS_BENCH_DIR="${PROJECT_BINARY_DIR}/bench"
  SAFEHANDS_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  SAFEHANDS_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_build_upper}} ${_compile_options}")

# the commit the binary is built from (tools/git_info.cmake), checked at every build
add_custom_target(safehands_git_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/git_info.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/git_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/git_info.hpp
  COMMENT "" VERBATIM)
add_dependencies(safehands_cli safehands_git_info)
target_include_directories(safehands_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(safehands safehands_main.cpp)
target_link_libraries(safehands PRIVATE safehands_cli)
