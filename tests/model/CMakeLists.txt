decant_test(decant_model_test
  SOURCES shape_test.cpp robot_model_test.cpp parametric_gripper_test.cpp srdf_test.cpp container_model_test.cpp container_rim_test.cpp inner_volume_test.cpp material_model_test.cpp
          scene_model_test.cpp model_library_test.cpp model_limits_test.cpp
          container_family_test.cpp
  LIBS decant::model)
