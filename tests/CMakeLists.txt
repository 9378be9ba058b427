# GoogleTest suite: tests/<layer>/<concept>_test.cpp, one executable per layer, each test case
# registered with ctest. Tests read the shipped models from the source tree.
include(GoogleTest)

# decant_test(NAME SOURCES ... LIBS ...): a test executable whose cases ctest discovers.
function(decant_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE DECANT_TEST_MODEL_DIR="${DECANT_SOURCE_MODEL_DIR}")
  target_compile_options(${name} PRIVATE ${DECANT_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
endfunction()

# All layers by default; a subset (e.g. -DDECANT_TEST_LAYERS="core;model") speeds up work on one layer.
set(DECANT_TEST_LAYERS "core;model;kinematics;collision;validation;cli" CACHE STRING "Layers whose tests are built")
foreach(layer IN LISTS DECANT_TEST_LAYERS)
  add_subdirectory(${layer})
endforeach()
