# The planning service (issue 7): the protobuf/gRPC messages generated from proto/ at build time,
# the request decoder and response encoder, the transport-independent engine, and the gRPC server.
find_package(Protobuf REQUIRED)
find_package(gRPC REQUIRED)
find_program(DECANT_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

set(proto_dir ${PROJECT_SOURCE_DIR}/proto)
set(proto_file ${proto_dir}/decant/v1/planning.proto)
set(generated_dir ${CMAKE_BINARY_DIR}/generated)
set(generated
  ${generated_dir}/decant/v1/planning.pb.cc ${generated_dir}/decant/v1/planning.pb.h
  ${generated_dir}/decant/v1/planning.grpc.pb.cc ${generated_dir}/decant/v1/planning.grpc.pb.h)
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${generated_dir}
  COMMAND protobuf::protoc -I${proto_dir} --cpp_out=${generated_dir} --grpc_out=${generated_dir}
          --plugin=protoc-gen-grpc=${DECANT_GRPC_CPP_PLUGIN} ${proto_file}
  DEPENDS ${proto_file}
  COMMENT "Generating the C++ messages and stubs of decant/v1/planning.proto"
  VERBATIM)

# The generated messages and stubs, compiled without our warning flags (the code is protoc's).
add_library(decant_proto ${generated})
add_library(decant::proto ALIAS decant_proto)
set_target_properties(decant_proto PROPERTIES EXPORT_NAME proto OUTPUT_NAME decant_proto)
target_include_directories(decant_proto PUBLIC
  $<BUILD_INTERFACE:${generated_dir}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(decant_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
install(TARGETS decant_proto EXPORT decantTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${generated_dir}/decant/v1/planning.pb.h ${generated_dir}/decant/v1/planning.grpc.pb.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/decant/v1)
install(FILES ${proto_file} DESTINATION ${CMAKE_INSTALL_DATADIR}/decant/proto/decant/v1)

decant_layer(service
  SOURCES
    client_text.cpp
    message_walk.cpp
    model_catalog.cpp
    request_decoder.cpp
    response_encoder.cpp
    scene_encoder.cpp
    service_config.cpp
    call_stats.cpp
    admission_queue.cpp
    context_pool.cpp
    planning_engine.cpp
    planning_server.cpp
  PUBLIC_DEPS decant::proto decant::planners decant::learners decant::model decant::core
  PRIVATE_DEPS yaml-cpp)
# The strict YAML reader of the model layer (file, line and field in every error) reads the config.
target_include_directories(decant_service PRIVATE ${PROJECT_SOURCE_DIR}/src/model)
