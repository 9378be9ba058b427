# The libFuzzer targets: fuzz_requests over request decoding and validation (issue 7 §3) and the
# JSON readers of users' files (issue 17), fuzz_service over every RPC of the service (issue 21).
# Clang only; enabled by -DDECANT_FUZZ=ON together with -DDECANT_SANITIZE=ON
# (benchmarks/fuzz/run_fuzz.sh configures, builds and runs either in a build directory of its own).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DECANT_FUZZ needs clang's libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# Coverage feedback from the code under test: the decoder and the engine (service), the model
# readers behind inline container YAML (model), the situation checks and the planners (planners),
# and the JSON reader (core) with the readers of users' JSON files behind it (learners: store import
# and states; tactile: lifts); for SimulatePour, the pouring procedure (skills), the simulator (sim)
# and its service glue (sim_service).
foreach(layer decant_service decant_model decant_planners decant_core decant_learners decant_tactile
              decant_skills decant_sim decant_sim_service)
  target_compile_options(${layer} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

# The fuzz target; `fuzz_requests -write_seeds=DIR` writes the seed corpus (valid requests and a
# few malformed ones from tests/service/malformed_requests.cpp) and exits.
add_executable(fuzz_requests fuzz_requests.cpp ${PROJECT_SOURCE_DIR}/tests/service/malformed_requests.cpp)
target_include_directories(fuzz_requests PRIVATE ${PROJECT_SOURCE_DIR}/tests/service)
target_link_libraries(fuzz_requests PRIVATE decant::service decant::learners decant::tactile)
target_compile_options(fuzz_requests PRIVATE -fsanitize=fuzzer ${DECANT_WARNINGS})
target_link_options(fuzz_requests PRIVATE -fsanitize=fuzzer)
target_compile_definitions(fuzz_requests PRIVATE DECANT_FUZZ_MODEL_DIR="${DECANT_SOURCE_MODEL_DIR}")

# The target over every RPC (issue 21): each input is one call through the planning engine, the
# code the gRPC server forwards to, with the shipped models, an SQLite store and the kinematic pour
# simulator. `fuzz_service -write_seeds=DIR` writes its seed corpus (the valid bases of every RPC).
add_executable(fuzz_service fuzz_service.cpp ${PROJECT_SOURCE_DIR}/tests/service/malformed_requests.cpp)
target_include_directories(fuzz_service PRIVATE ${PROJECT_SOURCE_DIR}/tests/service)
target_link_libraries(fuzz_service PRIVATE decant::sim_service decant::service)
target_compile_options(fuzz_service PRIVATE -fsanitize=fuzzer ${DECANT_WARNINGS})
target_link_options(fuzz_service PRIVATE -fsanitize=fuzzer)
target_compile_definitions(fuzz_service PRIVATE DECANT_FUZZ_MODEL_DIR="${DECANT_SOURCE_MODEL_DIR}")
