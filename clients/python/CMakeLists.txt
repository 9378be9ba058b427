# The Python client (issue 7 §2): stubs generated at build time into ${CMAKE_BINARY_DIR}/python
# (never committed), the decant_client package beside this file, and its test against a real
# `decant serve`. Debian's python3-* packages load only under /usr/bin/python3, hence DECANT_PYTHON.
#
# The stubs come from Debian's protoc (protobuf-compiler) with its grpc_python_plugin
# (protobuf-compiler-grpc): the same versions as python3-protobuf and python3-grpcio, and a protoc
# that knows proto3 `optional`. (python3-grpc-tools' `python3 -m grpc_tools.protoc` bundles
# protoc 3.5.1 on Debian 12, which refuses the proto's `optional` fields; it serves as the
# generator only when the system plugin is missing.)
set(DECANT_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter with Debian's python3-grpcio and python3-protobuf")

set(decant_python_ok TRUE)
if(NOT EXISTS ${DECANT_PYTHON})
  message(WARNING "DECANT_PYTHON '${DECANT_PYTHON}' not found: the Python client's stubs and test are skipped")
  set(decant_python_ok FALSE)
else()
  execute_process(COMMAND ${DECANT_PYTHON} -c "import grpc, google.protobuf"
    RESULT_VARIABLE decant_python_modules OUTPUT_QUIET ERROR_QUIET)
  if(NOT decant_python_modules EQUAL 0)
    message(WARNING "${DECANT_PYTHON} cannot import grpc and google.protobuf (Debian: python3-grpcio python3-protobuf): "
                    "the Python client's stubs and test are skipped")
    set(decant_python_ok FALSE)
  endif()
endif()

if(decant_python_ok)
  find_program(DECANT_PROTOC NAMES protoc)
  find_program(DECANT_GRPC_PYTHON_PLUGIN NAMES grpc_python_plugin)
  set(proto_dir ${PROJECT_SOURCE_DIR}/proto)
  set(proto_file ${proto_dir}/decant/v1/planning.proto)
  set(python_out ${CMAKE_BINARY_DIR}/python)
  if(DECANT_PROTOC AND DECANT_GRPC_PYTHON_PLUGIN)
    set(generate ${DECANT_PROTOC} --plugin=protoc-gen-grpc_python=${DECANT_GRPC_PYTHON_PLUGIN})
  else()
    execute_process(COMMAND ${DECANT_PYTHON} -c "import grpc_tools.protoc"
      RESULT_VARIABLE decant_grpc_tools OUTPUT_QUIET ERROR_QUIET)
    if(decant_grpc_tools EQUAL 0)
      set(generate ${DECANT_PYTHON} -m grpc_tools.protoc)
    else()
      message(WARNING "neither protoc with grpc_python_plugin (protobuf-compiler, protobuf-compiler-grpc) nor "
                      "${DECANT_PYTHON} -m grpc_tools.protoc (python3-grpc-tools) found: the Python client's stubs "
                      "and test are skipped")
      set(decant_python_ok FALSE)
    endif()
  endif()
endif()

if(decant_python_ok)
  set(stubs
    ${python_out}/decant/__init__.py ${python_out}/decant/v1/__init__.py
    ${python_out}/decant/v1/planning_pb2.py ${python_out}/decant/v1/planning_pb2_grpc.py)
  add_custom_command(
    OUTPUT ${stubs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${python_out}/decant/v1
    COMMAND ${generate} -I${proto_dir} --python_out=${python_out} --grpc_python_out=${python_out} ${proto_file}
    COMMAND ${CMAKE_COMMAND} -E touch ${python_out}/decant/__init__.py ${python_out}/decant/v1/__init__.py
    DEPENDS ${proto_file}
    COMMENT "Generating the Python messages and stubs of decant/v1/planning.proto"
    VERBATIM)
  add_custom_target(decant_python_stubs ALL DEPENDS ${stubs})

  if(DECANT_BUILD_TESTS)
    # The root enables testing after this directory is added; tests here need it on in this scope.
    enable_testing()
    add_test(NAME python.client
      COMMAND ${DECANT_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_client.py --decant $<TARGET_FILE:decant>)
    set_tests_properties(python.client PROPERTIES
      TIMEOUT 120
      ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR};PYTHONPATH=${python_out}:${CMAKE_CURRENT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endif()
endif()
