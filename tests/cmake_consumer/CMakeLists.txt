# A tiny project built against the *installed* decant package, as a user's would be.
cmake_minimum_required(VERSION 3.22)
project(decant_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(decant REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE decant::collision decant::validation decant::service)
target_compile_definitions(consumer PRIVATE CONSUMER_MODEL_DIR="${decant_MODEL_DIR}")
