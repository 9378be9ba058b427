cmake_minimum_required(VERSION 3.22)
project(decant VERSION 0.1.0 LANGUAGES CXX)

# decant: planning and learning robot pouring. One library target per layer (see DESIGN.md),
# each with a decant:: alias; explicit source lists live in each layer's CMakeLists.txt.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DECANT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(DECANT_BUILD_BENCHMARKS "Build the decant bench subcommands and micro benchmarks (needs KDL)" ON)
option(BUILD_SHARED_LIBS "Build the decant libraries as shared libraries" ON)
option(DECANT_BUILD_EXAMPLES "Build the examples under examples/" ON)
option(DECANT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DECANT_FUZZ "Build the libFuzzer target over request decoding (clang only; benchmarks/fuzz)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

if(DECANT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Eigen stops trusting malloc's 16-byte alignment under ASan and switches to its own aligned
  # allocator; Debian's OMPL and KDL were built without ASan and free with plain free(). Their Eigen
  # instantiations and ours meet in one process (symbol interposition), so all must agree
  # (REFERENCE §6: identical Eigen alignment settings across the build). ASan's malloc is 16-byte aligned.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

include(GNUInstallDirs)
# Relative run paths: the installed tree works wherever it is installed (or moved to), and a
# library finds its sibling decant libraries itself (a RUNPATH is not inherited by dependencies).
set(CMAKE_INSTALL_RPATH "$ORIGIN" "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Debian ships the C and the C++ NLopt configs under one package name; pick the C++ one
# (cmake/nlopt_cxx/NLoptConfig.cmake), which provides NLopt::nlopt_cxx.
find_package(NLoptCxx REQUIRED NAMES nlopt_cxx CONFIGS NLoptConfig.cmake)
find_package(fcl 0.7 REQUIRED)
find_package(ccd REQUIRED)
find_package(Bullet REQUIRED CONFIGS BulletConfig-float64.cmake)
find_package(urdfdom REQUIRED)
# The SRDF reader (src/model/srdf.cpp); tinyxml2 comes with urdfdom, linked here explicitly.
find_package(tinyxml2 REQUIRED CONFIG)
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(ompl 1.5 REQUIRED)
# CLI11 (header-only): the command line's options and generated help, for the `decant` executable and
# the `decant bench` subcommands only (linked PRIVATE there, never into a decant:: library).
find_package(CLI11 2.1 REQUIRED CONFIG)

# Where the shipped models live when running from the build tree; the installed tree uses
# ${CMAKE_INSTALL_FULL_DATADIR}/decant/models. DECANT_MODEL_DIR in the environment overrides both.
set(DECANT_SOURCE_MODEL_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models")
set(DECANT_INSTALL_MODEL_DIR "${CMAKE_INSTALL_FULL_DATADIR}/decant/models")

set(DECANT_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# decant_layer(NAME SOURCES ... DEPS ...): one library per layer, alias decant::NAME, exported.
function(decant_layer name)
  cmake_parse_arguments(L "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(decant_${name} ${L_SOURCES})
  add_library(decant::${name} ALIAS decant_${name})
  set_target_properties(decant_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME decant_${name})
  target_include_directories(decant_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(decant_${name} PUBLIC ${L_PUBLIC_DEPS} PRIVATE ${L_PRIVATE_DEPS})
  target_compile_options(decant_${name} PRIVATE ${DECANT_WARNINGS})
  install(TARGETS decant_${name} EXPORT decantTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

add_subdirectory(src/core)
add_subdirectory(src/model)
add_subdirectory(src/kinematics)
add_subdirectory(src/collision)
add_subdirectory(src/validation)
add_subdirectory(learners)
add_subdirectory(planners)
add_subdirectory(src/tactile)
add_subdirectory(src/skills)
add_subdirectory(src/sim)
add_subdirectory(src/service)
add_subdirectory(src/sim_service)
if(DECANT_FUZZ)
  add_subdirectory(benchmarks/fuzz)
endif()
if(DECANT_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
if(DECANT_BUILD_BENCHMARKS OR DECANT_BUILD_TESTS)
  add_subdirectory(tests/support)
  # KDL, for side-by-side comparisons in tests and benchmarks only (never in a decant:: library).
  # kdl_parser's own CMake config drags in ROS's ament machinery, so it is found directly.
  find_package(orocos_kdl REQUIRED)
  find_library(DECANT_KDL_PARSER_LIBRARY kdl_parser REQUIRED)
  find_path(DECANT_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp REQUIRED)
  add_library(decant_kdl INTERFACE)
  target_link_libraries(decant_kdl INTERFACE ${DECANT_KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
  target_include_directories(decant_kdl SYSTEM INTERFACE ${DECANT_KDL_PARSER_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
endif()
if(DECANT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
add_subdirectory(src/cli)
if(DECANT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
# The Python client: its stubs are generated at build time with Debian's python3-grpc-tools.
add_subdirectory(clients/python)

install(DIRECTORY include/decant DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/decant/models)

include(CMakePackageConfigHelpers)
install(EXPORT decantTargets NAMESPACE decant:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/decant)
configure_package_config_file(cmake/decantConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/decantConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/decant)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/decantConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/decantConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/decantConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/decant)

if(DECANT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
