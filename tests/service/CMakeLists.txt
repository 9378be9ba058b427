# The planning service: decoding and validation, the engine, and the real gRPC server on loopback.
decant_test(service_codec_test
  SOURCES request_decoder_test.cpp service_config_test.cpp response_encoder_test.cpp malformed_requests.cpp
          malformed_requests_test.cpp context_pool_test.cpp
  LIBS decant::service)
# The real server on a free loopback port, over gRPC (the malformed-request suite included).
decant_test(service_server_test
  SOURCES planning_server_test.cpp malformed_requests.cpp malformed_over_grpc_test.cpp
  LIBS decant::service decant::sim_service)
# A self-signed certificate and key for the TLS test (localhost and 127.0.0.1).
target_compile_definitions(service_server_test PRIVATE DECANT_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# Every invalid value of every field of every call, derived from the descriptors (issue 21).
decant_test(service_catalogue_test SOURCES field_catalogue_test.cpp hostile_client_test.cpp malformed_requests.cpp
  LIBS decant::service decant::sim_service)
# Concurrent callers of the engine and the server (also run under ThreadSanitizer: scripts/tsan).
decant_test(service_concurrency_test SOURCES concurrency_test.cpp LIBS decant::service)
# SIGKILL of a real `decant serve` process during a stream of ReportOutcome calls.
decant_test(service_durability_test SOURCES durability_test.cpp LIBS decant::service)
target_compile_definitions(service_durability_test PRIVATE DECANT_CLI_PATH="$<TARGET_FILE:decant>")
add_dependencies(service_durability_test decant)
