# Skills tests: the runtime on its own; the skills and procedures against the simulated robot.
decant_test(skills_runtime_test
  SOURCES state_machine_test.cpp
  LIBS decant::skills)
decant_test(skills_flow_test
  SOURCES flow_skills_test.cpp flow_controller_test.cpp forwarding_robot_test.cpp collision_guard_test.cpp
  LIBS decant::skills decant::sim)
decant_test(skills_procedure_test
  SOURCES pouring_procedure_test.cpp
  LIBS decant::skills decant::sim)
