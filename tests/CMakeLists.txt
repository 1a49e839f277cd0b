find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(engine_tests
  engine/lanes_test.cpp
  engine/dynamics_identities_test.cpp
  engine/analytic_test.cpp
  engine/batch_test.cpp
  engine/pd_drive_test.cpp)
target_include_directories(engine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(engine_tests PRIVATE safehands_constraint GTest::gtest_main)
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60)

add_executable(robots_tests robots/urdf_loader_test.cpp robots/shadow_hand_test.cpp)
target_include_directories(robots_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(robots_tests PRIVATE safehands_robots safehands_constraint GTest::gtest_main)
gtest_discover_tests(robots_tests DISCOVERY_TIMEOUT 60)

if(SAFEHANDS_WITH_MUJOCO)
  # Debian's mujocoConfig.cmake references a missing qhull include dir; link the library directly
  find_library(MUJOCO_LIBRARY mujoco REQUIRED)
  find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
  add_executable(mujoco_crosscheck_tests engine/mujoco_crosscheck_test.cpp collision/mujoco_contact_crosscheck_test.cpp)
  target_include_directories(mujoco_crosscheck_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(mujoco_crosscheck_tests SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(mujoco_crosscheck_tests PRIVATE safehands_robots safehands_constraint ${MUJOCO_LIBRARY} GTest::gtest_main)
  gtest_discover_tests(mujoco_crosscheck_tests DISCOVERY_TIMEOUT 60)
endif()

add_executable(collision_tests
  collision/resting_test.cpp
  collision/friction_test.cpp
  collision/impact_test.cpp
  collision/grasp_test.cpp
  collision/determinism_fault_test.cpp
  collision/narrowphase_test.cpp
  collision/link_damping_test.cpp)
target_include_directories(collision_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(collision_tests PRIVATE safehands_constraint GTest::gtest_main)
gtest_discover_tests(collision_tests DISCOVERY_TIMEOUT 60)

add_executable(constraint_tests constraint/constraint_solver_test.cpp constraint/joint_constraint_test.cpp)
target_include_directories(constraint_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(constraint_tests PRIVATE safehands_constraint GTest::gtest_main)
gtest_discover_tests(constraint_tests DISCOVERY_TIMEOUT 60)

add_executable(tasks_tests tasks/scenes_test.cpp tasks/hand_over_test.cpp tasks/floating_tasks_test.cpp tasks/layout_test.cpp)
target_include_directories(tasks_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tasks_tests PRIVATE safehands_tasks GTest::gtest_main)
if(SAFEHANDS_WITH_MUJOCO)  # the closed cup beside MuJoCo's
  target_include_directories(tasks_tests SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(tasks_tests PRIVATE ${MUJOCO_LIBRARY})
  target_compile_definitions(tasks_tests PRIVATE SAFEHANDS_WITH_MUJOCO=1)
endif()
gtest_discover_tests(tasks_tests DISCOVERY_TIMEOUT 60)

add_executable(tools_tests tools/renderer_test.cpp tools/curves_test.cpp tools/config_test.cpp tools/cli_test.cpp tools/replay_test.cpp
  tools/resume_test.cpp)
target_include_directories(tools_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tools_tests PRIVATE safehands_cli GTest::gtest_main)
target_compile_definitions(tools_tests PRIVATE SAFEHANDS_EXE="$<TARGET_FILE:safehands>"
  SAFEHANDS_MODELS="${PROJECT_SOURCE_DIR}/robots/models" SAFEHANDS_SOURCE="${PROJECT_SOURCE_DIR}")
add_dependencies(tools_tests safehands)
gtest_discover_tests(tools_tests DISCOVERY_TIMEOUT 60)

add_executable(rl_tests rl/networks_test.cpp rl/gemm_test.cpp rl/rollout_test.cpp rl/agent_test.cpp rl/learning_test.cpp rl/update_math_test.cpp rl/finite_check_test.cpp
  rl/checkpoint_test.cpp rl/batch_passes_test.cpp)
target_include_directories(rl_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rl_tests PRIVATE safehands_rl GTest::gtest_main)
gtest_discover_tests(rl_tests DISCOVERY_TIMEOUT 60)

add_executable(training_smoke_tests tasks/training_smoke_test.cpp)
target_include_directories(training_smoke_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(training_smoke_tests PRIVATE safehands_tasks safehands_rl GTest::gtest_main)
gtest_discover_tests(training_smoke_tests DISCOVERY_TIMEOUT 60)

# data-parallel training: the tests run under mpirun with two ranks (as root, OpenMPI asks for
# its allow-run-as-root variables)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  set(SAFEHANDS_MPIRUN ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} 2)
  # (containers often forbid the cross-memory attach OpenMPI's shared-memory transport tries first)
  set(SAFEHANDS_MPI_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMP_NUM_THREADS=1"
      "OMPI_MCA_btl_vader_single_copy_mechanism=none")
  if(SAFEHANDS_SANITIZE)  # OpenMPI keeps its start-up allocations to the end; every other test checks for leaks
    list(APPEND SAFEHANDS_MPI_ENV "ASAN_OPTIONS=detect_leaks=0")
  endif()
  add_executable(mpi_tests mpi/data_parallel_test.cpp)
  target_include_directories(mpi_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
  target_link_libraries(mpi_tests PRIVATE safehands_rl GTest::gtest MPI::MPI_CXX)
  add_test(NAME Mpi.DataParallelLearners COMMAND ${SAFEHANDS_MPIRUN} $<TARGET_FILE:mpi_tests>)
  add_test(NAME Mpi.TrainResumeAndAFailingRank
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_train_test.py $<TARGET_FILE:safehands>
                   ${MPIEXEC_EXECUTABLE})
  set_tests_properties(Mpi.DataParallelLearners Mpi.TrainResumeAndAFailingRank PROPERTIES
    ENVIRONMENT "${SAFEHANDS_MPI_ENV}" TIMEOUT 600)
endif()

# the installed binary finds its models and configs
add_test(NAME Install.InstalledBinaryFindsItsModelsAndConfigs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/install_test.sh ${PROJECT_BINARY_DIR})
add_test(NAME Models.EveryUrdfParsesInANamespaceAwareParser
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/robots/namespace_test.py ${PROJECT_SOURCE_DIR}/robots/models
                 ${PROJECT_SOURCE_DIR}/bench/fixtures)

# a binary of its own: it interposes malloc to count allocations (not under the sanitizers,
# which interpose malloc themselves)
if(NOT SAFEHANDS_SANITIZE)
  add_executable(allocation_tests support/allocation_counter.cpp tasks/allocation_test.cpp rl/allocation_test.cpp)
  target_include_directories(allocation_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(allocation_tests PRIVATE safehands_constraint safehands_rl GTest::gtest_main)
  gtest_discover_tests(allocation_tests DISCOVERY_TIMEOUT 60)
endif()

# the Python module, with pytest under Debian's /usr/bin/python3 (the one with numpy, torch, pytest)
if(TARGET _core)
  add_executable(reference_rollout python/reference_rollout.cpp)
  target_link_libraries(reference_rollout PRIVATE safehands_tasks)
  add_test(NAME Python.Module
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(Python.Module PROPERTIES ENVIRONMENT
    "PYTHONPATH=${SAFEHANDS_PYTHON_DIR};SAFEHANDS_EXE=$<TARGET_FILE:safehands>;SAFEHANDS_REFERENCE_ROLLOUT=$<TARGET_FILE:reference_rollout>")
endif()

# the plotting scripts under an interpreter without matplotlib
add_test(NAME Scripts.NameTheInterpreterWhenMatplotlibIsMissing
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/scripts_test.py)
# the comparison's report rules on synthetic runs (weights, time-to-solve, evaluations, redraw)
add_test(NAME Scripts.CompareReportsWhatItsRunsSay
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/compare_test.py)
# the defaults study's report and plan on synthetic runs (time-to-solve per variant, flags passed on)
add_test(NAME Scripts.DefaultsStudyReportsEachVariant
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/defaults_study_test.py)

# replay pages in headless Chromium
find_program(CHROMIUM_EXECUTABLE chromium)
if(CHROMIUM_EXECUTABLE)
  add_test(NAME Replay.PageLoadsAndDrawsInABrowser
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/replay_browser_test.py $<TARGET_FILE:safehands>)
else()
  message(WARNING "chromium not found: the replay browser test is not registered (tools/setup.sh installs it)")
endif()

# the fuzz targets' seed corpora and regression inputs, replayed without libFuzzer
add_subdirectory(fuzz)
