# constraint: the constraint solver (contacts with friction, joint limits, coupling bands,
# friction loss) and the physics step that runs every stage. Depends on collision.
add_library(safehands_constraint constraint_solver.cpp step.cpp)
target_include_directories(safehands_constraint PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(safehands_constraint PUBLIC safehands_collision)
