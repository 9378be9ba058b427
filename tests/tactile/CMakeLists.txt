# Tactile tests (issue 6).
decant_test(tactile_test
  SOURCES
    sensor_monitor_test.cpp
    fingertip_geometry_test.cpp
    mass_calibration_test.cpp
    mass_estimator_test.cpp
    grip_regulator_test.cpp
    tactile_image_test.cpp
    reactive_grasp_test.cpp
    rigidity_test.cpp
    tactile_servo_test.cpp
  LIBS decant::tactile)
