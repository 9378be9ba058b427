decant_layer(kinematics
  SOURCES
    kinematic_model.cpp
    forward_kinematics.cpp
    inverse_kinematics.cpp
    joint_trajectory.cpp
    trajectory_sampling.cpp
    trajectory_limits.cpp
    situation_kinematics.cpp
  PUBLIC_DEPS decant::model Eigen3::Eigen
  PRIVATE_DEPS NLopt::nlopt_cxx)
