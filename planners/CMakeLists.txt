# OMPL stays private: no OMPL type appears in a public header.
decant_layer(planners
  SOURCES
    situation.cpp
    plan_status.cpp
    planner_context.cpp
    grasp_planner.cpp
    pour_planner.cpp
    path_planner.cpp
    ompl_planner.cpp
    regrasp_planner.cpp
    spreading_planner.cpp
    outcome.cpp
    parameter_table.cpp
    tipping_check.cpp
    planner_support.cpp
  PUBLIC_DEPS decant::learners decant::validation decant::collision decant::kinematics decant::model decant::core
  PRIVATE_DEPS ${OMPL_LIBRARIES})
target_include_directories(decant_planners SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
