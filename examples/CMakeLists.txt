# Examples that link the decant libraries directly, as a robot executive would.
add_executable(decant_example_executive embedded_executive/main.cpp)
target_link_libraries(decant_example_executive PRIVATE decant::skills decant::sim decant::planners decant::learners)
target_compile_options(decant_example_executive PRIVATE ${DECANT_WARNINGS})
