# tests of the collision layer: the allowed-collision matrix and the FCL world on hand-built scenes
# with known answers, then the shipped iiwa14 default scene; the worlds' bounds on shapes and poses.
decant_test(decant_collision_test
  SOURCES allowed_collision_matrix_test.cpp collision_world_test.cpp collision_limits_test.cpp
  LIBS decant::collision)
