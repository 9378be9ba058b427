# Simulators (issues 5 and 6): the tactile hands, their sensors and objects, the scripted outflow,
# the flow model and the simulated robot.
decant_layer(sim
  SOURCES
    optical_force_sensor.cpp
    scripted_outflow.cpp
    trx_hand_sim.cpp
    tactile_objects.cpp
    finger_probe_sim.cpp
    sdh_hand_sim.cpp
    flow_model.cpp
    simulated_robot.cpp
    world_perturbation.cpp
  PUBLIC_DEPS decant::skills decant::tactile decant::collision decant::kinematics decant::model decant::core Eigen3::Eigen)
