# Bullet is built in double precision (Debian's -float64 libraries) and stays private.
decant_layer(validation
  SOURCES
    validation_world.cpp
  PUBLIC_DEPS decant::collision decant::kinematics
  PRIVATE_DEPS ${BULLET_LIBRARIES})
target_include_directories(decant_validation SYSTEM PRIVATE ${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR})
target_compile_definitions(decant_validation PRIVATE ${BULLET_DEFINITIONS})
