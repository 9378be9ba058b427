decant_layer(model
  SOURCES
    model_error.cpp
    model_limits.cpp
    shape.cpp
    yaml_reader.cpp
    robot_model.cpp
    parametric_gripper.cpp
    srdf.cpp
    container_model.cpp
    container_rim.cpp
    container_writer.cpp
    container_family.cpp
    inner_volume.cpp
    material_model.cpp
    scene_model.cpp
    situation.cpp
    model_library.cpp
  PUBLIC_DEPS decant::core
  PRIVATE_DEPS yaml-cpp ${urdfdom_LIBRARIES} tinyxml2::tinyxml2)
target_include_directories(decant_model SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
target_compile_definitions(decant_model PRIVATE
  DECANT_SOURCE_MODEL_DIR="${DECANT_SOURCE_MODEL_DIR}"
  DECANT_INSTALL_MODEL_DIR="${DECANT_INSTALL_MODEL_DIR}")
