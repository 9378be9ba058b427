# OMPL stays private: no OMPL type appears in a public header.
decant_layer(planners
  SOURCES
    plan_report.cpp
    parameter_table.cpp
    grasp_parameters.cpp
    pour_parameters.cpp
    path_parameters.cpp
    ompl_parameters.cpp
    regrasp_parameters.cpp
    spreading_parameters.cpp
    planner_context.cpp
    planner_support.cpp
    grasp_planner.cpp
    pour_planner.cpp
    path_planner.cpp
    ompl_planner.cpp
    regrasp_planner.cpp
    spreading_planner.cpp
    outcome.cpp
    tipping_check.cpp
    stream_landing.cpp
  PUBLIC_DEPS decant::learners decant::validation decant::collision decant::kinematics decant::model decant::core
  PRIVATE_DEPS ${OMPL_LIBRARIES})
target_include_directories(decant_planners SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
