# The `decant bench` subcommands (whole runs writing JSON) and Google Benchmark micro timings.
# KDL is linked here for side-by-side comparisons only; it never enters a decant:: library.
add_library(decant_bench STATIC
  bench_command.cpp
  bench_common.cpp
  bench_ik.cpp
  bench_collision.cpp
  bench_cmaes.cpp
  bench_experience.cpp
  bench_warmstart.cpp
  bench_planners.cpp
  bench_tactile.cpp
  bench_success.cpp
  success_scenes.cpp
  bench_flow.cpp
  bench_flow_cross_check.cpp
  bench_service.cpp
  bench_hostile.cpp
  service_bench_common.cpp
  # The generated requests of the service's validation suite, for the hostile client's stream.
  ${PROJECT_SOURCE_DIR}/tests/service/malformed_requests.cpp)
target_include_directories(decant_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(decant_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/service)
# Each subcommand declares its options with CLI11, checked by the command line's validators (src/cli).
target_include_directories(decant_bench PRIVATE ${PROJECT_SOURCE_DIR}/src/cli)
target_link_libraries(decant_bench
  PUBLIC decant::core
  PRIVATE decant::model decant::kinematics decant::collision decant::validation decant::learners decant::planners
          decant::tactile decant::skills decant::sim decant::service decant::sim_service decant::test_support decant_kdl CLI11::CLI11)
target_compile_options(decant_bench PRIVATE ${DECANT_WARNINGS})

add_executable(decant_micro_benchmarks micro_benchmarks.cpp)
target_link_libraries(decant_micro_benchmarks PRIVATE decant::kinematics decant::collision decant::validation
  decant::learners benchmark::benchmark benchmark::benchmark_main)
