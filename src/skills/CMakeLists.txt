# Skills (issue 5): the state-machine runtime, the robot interface, the flow-control skills and the
# whole pouring and spreading procedures. Talks to robots only through RobotInterface.
decant_layer(skills
  SOURCES
    trace.cpp
    robot_interface.cpp
    state_machine.cpp
    robot_clock.cpp
    forwarding_robot.cpp
    collision_guard.cpp
    flow_monitor.cpp
    flow_skills.cpp
    onset_controller.cpp
    flow_controller.cpp
    pouring_procedure.cpp
  PUBLIC_DEPS decant::planners decant::learners decant::kinematics decant::model decant::tactile decant::core Eigen3::Eigen)
