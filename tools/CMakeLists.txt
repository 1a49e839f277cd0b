find_package(PNG REQUIRED)
add_library(safehands_renderer renderer.cpp curves.cpp)
target_include_directories(safehands_renderer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(safehands_renderer PUBLIC safehands_engine PRIVATE safehands_collision PNG::PNG)

add_executable(safehands safehands_main.cpp)
target_link_libraries(safehands PRIVATE safehands_tasks safehands_renderer safehands_rl)
