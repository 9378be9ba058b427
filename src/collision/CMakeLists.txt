decant_layer(collision
  SOURCES
    allowed_collision_matrix.cpp
    collision_limits.cpp
    collision_world.cpp
    trajectory_check.cpp
    collision_scene.cpp
    situation_scene.cpp
  PUBLIC_DEPS decant::kinematics
  PRIVATE_DEPS fcl ccd)
