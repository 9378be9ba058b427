# The planning service's command-line clients (issue 7 §2) as a user runs them: `decant plan`,
# `decant report` and `decant store`, in process, against the shipped models, and against a real
# `decant serve` on a free loopback port. Small fixed budgets and seeds keep each test well under
# a few seconds. Included from tests/cli/CMakeLists.txt.
set(cli_env "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
set(cli_data ${CMAKE_CURRENT_LIST_DIR}/data)
set(cli_budget --seed 1 --evaluations 100)

# A run whose exit code and output are both checked (ctest's PASS_REGULAR_EXPRESSION alone
# ignores the exit code).
function(decant_cli_expect name exit_code regex)
  add_test(NAME ${name}
    COMMAND ${CMAKE_COMMAND} -DEXPECT_EXIT=${exit_code} "-DEXPECT_OUTPUT=${regex}"
            -P ${CMAKE_CURRENT_LIST_DIR}/expect_exit.cmake -- $<TARGET_FILE:decant> ${ARGN})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${cli_env}" TIMEOUT 60)
endfunction()

# Each planner in process on the shipped scene.
decant_cli_expect(cli.plan_grasp_json 0 "\"status\":\"SUCCESS\".*\"grasp_pose\":{\"position\":{\"x\":0\\.[0-9]+"
  plan grasp --scene iiwa14_default ${cli_budget} --json)
decant_cli_expect(cli.plan_grasp_readable 0
  "plan grasp: SUCCESS \\(in process, no store\\).*parameters: a1 = [-0-9.]+, a2 = [-0-9.]+, ratio = 0\\.[0-9]+.*grasp pose: position.*start source: random"
  plan grasp --scene iiwa14_default ${cli_budget})
decant_cli_expect(cli.plan_pour 0
  "plan pour: SUCCESS.*held: where a grasp plan \\(score 0\\.[0-9]+\\) holds it.*parameters: source_angle = .*pour pose: position.*lowering: [1-9][0-9]* points"
  plan pour --scene iiwa14_default ${cli_budget})
decant_cli_expect(cli.plan_regrasp 0 "plan regrasp: SUCCESS.*parameters: dx = .*re-grasp pose: position"
  plan regrasp --scene iiwa14_default ${cli_budget})
decant_cli_expect(cli.plan_path_hermite 0
  "plan path: SUCCESS.*method: PATH_METHOD_HERMITE.*parameters: plane_angle = .*trajectory: [1-9][0-9]* points"
  plan path --scene iiwa14_default --method hermite ${cli_budget})
decant_cli_expect(cli.plan_path_ompl 0 "plan path: SUCCESS.*method: PATH_METHOD_OMPL.*trajectory: [1-9][0-9]* points"
  plan path --scene iiwa14_default --method ompl ${cli_budget})
# A planning failure is a result, not an error: printed, exit 1.
decant_cli_expect(cli.plan_grasp_out_of_reach 1
  "plan grasp: (NO_IK_SOLUTION|INFEASIBLE) .*0 valid.*random tries"
  plan grasp --scene ${cli_data}/unreachable_source.yaml ${cli_budget})
decant_cli_expect(cli.plan_pour_cannot_hold 1 "holding the source: the grasp plan ended (NO_IK_SOLUTION|INFEASIBLE)"
  plan pour --scene ${cli_data}/unreachable_source.yaml ${cli_budget})
# A scene file (the shipped scene by its path) and a named planner parameter.
decant_cli_expect(cli.plan_grasp_scene_file 0 "plan grasp: SUCCESS"
  plan grasp --scene ${DECANT_SOURCE_MODEL_DIR}/scenes/iiwa14_default.yaml ${cli_budget} --param max_tilt=1.2)
# Spreading over the scene's receiver (at least half its mouth covered) and over a polygon.
decant_cli_expect(cli.plan_spreading_scene 0 "\"status\":\"SUCCESS\".*\"covered_fraction\":(0\\.[5-9]|1)"
  plan spreading --scene iiwa14_default --json)
add_test(NAME cli.plan_spreading_polygon
  COMMAND decant plan spreading --polygon "0,0;0.2,0;0.2,0.12;0,0.12")
set_tests_properties(cli.plan_spreading_polygon PROPERTIES
  PASS_REGULAR_EXPRESSION "plan spreading: SUCCESS.*over: --polygon.*cycles: [1-9]" ENVIRONMENT "${cli_env}")

# Bad input: the file, field or option is named; the exit code says which kind of error.
decant_cli_expect(cli.plan_bad_scene_file 3 "bad_scene\\.yaml:5: field 'table\\.size\\[1\\]'"
  plan grasp --scene ${cli_data}/bad_scene.yaml)
decant_cli_expect(cli.plan_missing_scene_file 3 "no_such_scene\\.yaml"
  plan grasp --scene ${CMAKE_CURRENT_BINARY_DIR}/no_such_scene.yaml)
decant_cli_expect(cli.plan_unknown_scene 1
  "PlanGrasp failed: INVALID_ARGUMENT: argument 'situation\\.scene': unknown scene 'no_such_scene'"
  plan grasp --scene no_such_scene)
decant_cli_expect(cli.plan_unknown_option 2 "argument '--frobnicate': unknown option"
  plan grasp --scene iiwa14_default --frobnicate)
decant_cli_expect(cli.plan_missing_value 2 "argument '--evaluations': expects a value"
  plan grasp --scene iiwa14_default --evaluations)
decant_cli_expect(cli.plan_bad_value 2 "argument '--seed': expects a non-negative integer, got 'many'"
  plan grasp --scene iiwa14_default --seed many)
decant_cli_expect(cli.plan_unknown_param 1
  "INVALID_ARGUMENT: argument 'options\\.parameters\\[\"frobnicate\"\\]': unknown parameter; known: .*max_tilt"
  plan grasp --scene iiwa14_default --param frobnicate=1)
decant_cli_expect(cli.plan_unknown_planner 2 "unknown planner 'teleport'" plan teleport --scene iiwa14_default)
decant_cli_expect(cli.plan_grasp_rim 0 "family: rim" plan grasp --scene iiwa14_default --family rim)
decant_cli_expect(cli.plan_grasp_family_refused 1 "INVALID_ARGUMENT: argument 'family': the source 'cup_wide' has no handle"
  plan grasp --scene iiwa14_default --family handle)
decant_cli_expect(cli.report_needs_store 2 "argument '--store': is required without --server"
  report grasp --scene iiwa14_default --parameters 0.1,0.2,0.5 --success)
decant_cli_expect(cli.report_success_and_stage 2 "argument '--stage': contradicts --success"
  report grasp --scene iiwa14_default --parameters 0.1,0.2,0.5 --success --stage grasp --store unused.sqlite)
decant_cli_expect(cli.store_stats_missing_file 1 "experience store '.*no_such_store\\.sqlite': no such file"
  store stats --store ${CMAKE_CURRENT_BINARY_DIR}/no_such_store.sqlite)

# plan -> report -> export -> import -> export (byte-identical) -> warm start, corrupt import, prune.
add_test(NAME cli.store_round_trip
  COMMAND /bin/sh ${CMAKE_CURRENT_LIST_DIR}/store_round_trip.sh $<TARGET_FILE:decant>
          ${CMAKE_CURRENT_BINARY_DIR}/store_round_trip)
set_tests_properties(cli.store_round_trip PROPERTIES ENVIRONMENT "${cli_env}" TIMEOUT 60
  PASS_REGULAR_EXPRESSION "store_round_trip: ok" FIXTURES_SETUP cli_store)
# The round trip's imported store: one grasp success and one pour bad example.
add_test(NAME cli.store_stats
  COMMAND decant store stats --store ${CMAKE_CURRENT_BINARY_DIR}/store_round_trip/b.sqlite --json)
set_tests_properties(cli.store_stats PROPERTIES FIXTURES_REQUIRED cli_store
  PASS_REGULAR_EXPRESSION "\"entries\":2,\"by_planner\":{\"grasp\":{\"entries\":1,\"poison\":0},\"grasp_handle\":{\"entries\":0,\"poison\":0},\"grasp_rim\":{\"entries\":0,\"poison\":0},\"pour\":{\"entries\":1,\"poison\":1},\"path\":{\"entries\":0,\"poison\":0},\"regrasp\":{\"entries\":0,\"poison\":0}},\"other\":0}")

# The client against a real server on a free loopback port (bearer token from the config).
add_test(NAME cli.plan_over_server
  COMMAND /bin/sh ${CMAKE_CURRENT_LIST_DIR}/plan_over_server.sh $<TARGET_FILE:decant>
          ${cli_data}/token_server.yaml ${CMAKE_CURRENT_BINARY_DIR}/plan_over_server)
set_tests_properties(cli.plan_over_server PROPERTIES ENVIRONMENT "${cli_env}" TIMEOUT 60
  PASS_REGULAR_EXPRESSION "plan_over_server: ok")
