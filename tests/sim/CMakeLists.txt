# Simulator tests (issues 5 and 6).
decant_test(sim_test
  SOURCES
    optical_force_sensor_test.cpp
    scripted_outflow_test.cpp
    trx_hand_sim_test.cpp
    grasp_sims_test.cpp
    flow_model_test.cpp
  LIBS decant::sim decant::tactile)

# The simulated robot: real FCL world, real IK, real flow model.
decant_test(sim_robot_test
  SOURCES simulated_robot_test.cpp world_perturbation_test.cpp
  LIBS decant::sim decant::planners)

# The physics world on Bullet dynamics (issue 20).
decant_test(sim_physics_test
  SOURCES physics_world_test.cpp physics_arm_test.cpp physics_container_test.cpp particle_material_test.cpp
    tilt_run_test.cpp flow_calibration_fit_test.cpp
  LIBS decant::sim decant::planners)

# The physics simulator as a robot: the whole pouring procedure on it (about a minute of physics).
decant_test(sim_physics_robot_test
  SOURCES physics_robot_test.cpp
  LIBS decant::sim decant::skills decant::planners)
