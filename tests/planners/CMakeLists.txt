# One executable per planner concept group, so that each builds and runs on its own.
decant_test(planners_test
  SOURCES planner_context_test.cpp grasp_planner_test.cpp pour_planner_test.cpp
          regrasp_planner_test.cpp outcome_test.cpp parameter_table_test.cpp planner_support_test.cpp
          stream_landing_test.cpp
  LIBS decant::planners)
decant_test(planners_path_test SOURCES path_planner_test.cpp LIBS decant::planners)
decant_test(planners_ompl_test SOURCES ompl_planner_test.cpp LIBS decant::planners)
decant_test(planners_spreading_test SOURCES spreading_planner_test.cpp LIBS decant::planners)
