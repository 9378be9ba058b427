# Tests of the kinematics layer. KDL (decant_kdl: orocos-kdl and kdl_parser, found by the root
# CMakeLists) is an independent reference for FK and Jacobians here; it never enters a decant:: library.
decant_test(decant_kinematics_test
  SOURCES kinematic_model_test.cpp forward_kinematics_test.cpp inverse_kinematics_test.cpp joint_trajectory_test.cpp trajectory_limits_test.cpp
          situation_kinematics_test.cpp
  LIBS decant::kinematics decant_kdl)
