# Bullet is built in double precision (Debian's -float64 libraries) and stays private. Only the
# collision module and LinearMath are linked: BULLET_LIBRARIES also names
# BulletInverseDynamics-float64, which Debian's libbullet-dev does not ship.
decant_layer(validation
  SOURCES
    validation_world.cpp
  PUBLIC_DEPS decant::collision decant::kinematics
  PRIVATE_DEPS BulletCollision-float64 LinearMath-float64)
target_include_directories(decant_validation SYSTEM PRIVATE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_compile_definitions(decant_validation PRIVATE ${BULLET_DEFINITIONS})
