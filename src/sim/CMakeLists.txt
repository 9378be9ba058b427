# Simulators (issues 5 and 6): the tactile hands, their sensors and objects, the scripted outflow,
# the flow model and the simulated robot; the physics world on Bullet dynamics (issue 20).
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
    physics_world.cpp
    physics_arm.cpp
    physics_container.cpp
    particle_material.cpp
    particle_set.cpp
    physics_robot.cpp
    tilt_run.cpp
    flow_calibration_fit.cpp
  PUBLIC_DEPS decant::skills decant::learners decant::tactile decant::collision decant::kinematics decant::model decant::core Eigen3::Eigen
  PRIVATE_DEPS BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)
# Bullet in double precision stays private (as in the validation layer).
target_include_directories(decant_sim SYSTEM PRIVATE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_compile_definitions(decant_sim PRIVATE ${BULLET_DEFINITIONS})
