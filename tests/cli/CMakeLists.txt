# The command line as a user runs it: exit codes and messages.
add_test(NAME cli.models_check COMMAND decant models check --dir ${DECANT_SOURCE_MODEL_DIR})
add_test(NAME cli.models_list COMMAND decant models list)
set_tests_properties(cli.models_list PROPERTIES PASS_REGULAR_EXPRESSION "robots \\([0-9]+\\):.*iiwa14"
  ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
add_test(NAME cli.unknown_command COMMAND decant frobnicate)
set_tests_properties(cli.unknown_command PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli.bad_models_dir COMMAND decant models check --dir /no/such/dir)
set_tests_properties(cli.bad_models_dir PROPERTIES WILL_FAIL TRUE)
# Generated containers (issue 18): written, checked, byte-identical on a rerun, never overwritten.
add_test(NAME cli.models_generate COMMAND ${CMAKE_COMMAND} -DDECANT=$<TARGET_FILE:decant>
  -DWORK=${CMAKE_CURRENT_BINARY_DIR}/models_generate -DDOCS=${PROJECT_SOURCE_DIR}/docs/model_formats.md
  -P ${CMAKE_CURRENT_SOURCE_DIR}/models_generate.cmake)
set_tests_properties(cli.models_generate PROPERTIES PASS_REGULAR_EXPRESSION "models_generate: ok" TIMEOUT 120)
# Issue 20: the flow calibration writes its block into a copy of the material files.
add_test(NAME cli.models_calibrate_flow COMMAND ${CMAKE_COMMAND} -DDECANT=$<TARGET_FILE:decant>
  -DMODELS=${DECANT_SOURCE_MODEL_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/models_calibrate_flow
  -P ${CMAKE_CURRENT_SOURCE_DIR}/models_calibrate_flow.cmake)
set_tests_properties(cli.models_calibrate_flow PROPERTIES PASS_REGULAR_EXPRESSION "models_calibrate_flow: ok" TIMEOUT 600)
if(DECANT_BUILD_BENCHMARKS)
  add_test(NAME cli.bench_unknown_option COMMAND decant bench ik --frobnicate)
  set_tests_properties(cli.bench_unknown_option PROPERTIES WILL_FAIL TRUE)

  # Small end-to-end runs of both benchmarks; the full-size runs are `decant bench ...` themselves.
  add_test(NAME cli.bench_ik_smoke COMMAND decant bench ik --robot iiwa14 --samples 200
    --json ${CMAKE_CURRENT_BINARY_DIR}/bench_ik.json)
  set_tests_properties(cli.bench_ik_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"solve_rate\""
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
  add_test(NAME cli.bench_collision_smoke COMMAND decant bench collision --states 300
    --json ${CMAKE_CURRENT_BINARY_DIR}/bench_collision.json)
  set_tests_properties(cli.bench_collision_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"agreement\""
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
endif()
if(DECANT_BUILD_BENCHMARKS)
  # Quick end-to-end runs of the learners' benchmarks; each must print its JSON keys.
  set(key_cmaes "\"median_evals\"")
  set(key_experience "\"search_median_ms\"")
  set(key_warmstart "\"warm_median_evals\"")
  set(key_planners "\"valid_rate_on_feasible\"")
  foreach(bench cmaes experience warmstart planners)
    add_test(NAME cli.bench_${bench}_smoke COMMAND decant bench ${bench} --quick
      --json ${CMAKE_CURRENT_BINARY_DIR}/bench_${bench}.json)
    set_tests_properties(cli.bench_${bench}_smoke PROPERTIES PASS_REGULAR_EXPRESSION "${key_${bench}}" TIMEOUT 300)
  endforeach()
endif()
if(DECANT_BUILD_BENCHMARKS)
  # Quick end-to-end run of the tactile benchmark (issue 6); it must print its JSON keys.
  add_test(NAME cli.bench_tactile_smoke COMMAND decant bench tactile --quick
    --json ${CMAKE_CURRENT_BINARY_DIR}/bench_tactile.json)
  set_tests_properties(cli.bench_tactile_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"reactive_success_rate\"" TIMEOUT 300)
endif()
if(DECANT_BUILD_BENCHMARKS)
  # Quick end-to-end runs of the pouring benchmarks (issue 5); each must print its JSON keys.
  add_test(NAME cli.bench_success_smoke COMMAND decant bench success --trials 4 --episodes 2
    --json ${CMAKE_CURRENT_BINARY_DIR}/bench_success.json --markdown ${CMAKE_CURRENT_BINARY_DIR}/bench_success.md)
  set_tests_properties(cli.bench_success_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"second_episode_recovery\"" TIMEOUT 600
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
  # The same benchmark in both simulators on the same scene (issue 20): one trial that the physics
  # simulator runs (none unsupported), its keys inside the "physics" object beside the "kinematic" one. Under the sanitizers with
  # 300 particles: the code path for memory errors (at 600 the trial takes 11 minutes there; at 150
  # the particles are too large for the scene's bottle and no physics trial would run).
  if(DECANT_SANITIZE)
    set(physics_smoke_particles 300)
    set(physics_smoke_timeout 2700)
  else()
    set(physics_smoke_particles 600)
    set(physics_smoke_timeout 900)
  endif()
  add_test(NAME cli.bench_success_physics_smoke COMMAND decant bench success --sim both --trials 1 --episodes 1
    --particles ${physics_smoke_particles} --json ${CMAKE_CURRENT_BINARY_DIR}/bench_success_physics.json)
  set_tests_properties(cli.bench_success_physics_smoke PROPERTIES
    PASS_REGULAR_EXPRESSION "\"physics\": \\{\"robot\": \"iiwa14\", \"trials\": 1, \"episodes\": 1, \"seed\": 1, \"oracle\": false, \"sim\": \"physics\", \"particles_per_trial\": [0-9]+, \"physics_unsupported\": 0," TIMEOUT ${physics_smoke_timeout}
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
  # The flow cross-check (issue 20) on two sources: its JSON's held-out comparisons.
  add_test(NAME cli.bench_flow_cross_check_smoke COMMAND decant bench flow --cross-check --quick
    --json ${CMAKE_CURRENT_BINARY_DIR}/bench_flow_cross_check.json)
  set_tests_properties(cli.bench_flow_cross_check_smoke PROPERTIES
    PASS_REGULAR_EXPRESSION "\"held_out\": \\[\\{\"container\": \"mug\"" TIMEOUT 600
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
  # The honest success benchmark holds on any seed (issue 19 §5): three seeds of 30 trials whose
  # Wilson intervals overlap (success_seeds.py says why not the stricter rate-in-interval check),
  # no infeasible scene reported a success.
  # Under the sanitizers 10 trials a seed: the code path for memory errors (30 take 11 minutes there);
  # the interval check needs 27 feasible scenes a seed, so there it is printed, not checked.
  if(DECANT_SANITIZE)
    set(success_seed_trials 10)
  else()
    set(success_seed_trials 30)
  endif()
  add_test(NAME cli.bench_success_seeds COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/success_seeds.py
    --trials ${success_seed_trials} $<TARGET_FILE:decant> ${CMAKE_CURRENT_BINARY_DIR}/success_seeds 1 2 3)
  set_tests_properties(cli.bench_success_seeds PROPERTIES PASS_REGULAR_EXPRESSION "success_seeds: ok" TIMEOUT 600
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
  add_test(NAME cli.bench_flow_smoke COMMAND decant bench flow --quick --json ${CMAKE_CURRENT_BINARY_DIR}/bench_flow.json)
  set_tests_properties(cli.bench_flow_smoke PROPERTIES PASS_REGULAR_EXPRESSION "\"overshoot_ratio\"" TIMEOUT 600
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
endif()
if(DECANT_BUILD_EXAMPLES)
  # The embedding example: an executive implementing the robot interface, two pours, a store on disk.
  add_test(NAME examples.embedded_executive COMMAND decant_example_executive --fresh
    ${CMAKE_CURRENT_BINARY_DIR}/example_store.sqlite)
  set_tests_properties(examples.embedded_executive PROPERTIES PASS_REGULAR_EXPRESSION "pour 2: success" TIMEOUT 300
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
endif()
if(DECANT_BUILD_BENCHMARKS)
  # Quick end-to-end run of the service benchmark (issue 7): no errors, and its JSON keys.
  add_test(NAME cli.bench_service_smoke COMMAND decant bench service --quick
    --json ${CMAKE_CURRENT_BINARY_DIR}/bench_service.json)
  set_tests_properties(cli.bench_service_smoke PROPERTIES
    PASS_REGULAR_EXPRESSION "\"errors\": 0, \"throughput_per_s\".*\"p99_ms\"" TIMEOUT 120
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
endif()
# The service clients: `decant plan`, `report` and `store` in process and against a real server.
include(${CMAKE_CURRENT_SOURCE_DIR}/service_cli.cmake)
if(DECANT_BUILD_BENCHMARKS)
  # --models DIR (issue 18 §6): a missing folder, and a folder whose only source no gripper holds,
  # are refused naming why; the shipped models given as a folder run and list every container used.
  decant_cli_expect(cli.bench_success_models_missing 2 "container folder '/nonexistent_models' does not exist"
    bench success --models /nonexistent_models --trials 2)
  decant_cli_expect(cli.bench_success_models_unusable 2
    "no source container is usable \\(jar_wide: body: its graspable width 0.200 m exceeds the widest grasp, max_width 0.080 m; rim: its rim: no place"
    bench success --models ${CMAKE_CURRENT_SOURCE_DIR}/data/models_unusable --trials 2)
  decant_cli_expect(cli.bench_planners_models_unusable 2 "no source container is usable \\(jar_wide:"
    bench planners --models ${CMAKE_CURRENT_SOURCE_DIR}/data/models_unusable --situations 2)
  add_test(NAME cli.bench_success_models_folder COMMAND decant bench success --models ${PROJECT_SOURCE_DIR}/models
    --trials 2 --episodes 1)
  set_tests_properties(cli.bench_success_models_folder PROPERTIES
    PASS_REGULAR_EXPRESSION "\"containers\": \\[{\"name\": \"[a-z_0-9]+\", \"role\": \"source\", \"feasible_scenes\": " TIMEOUT 300)
  # Generated containers of every family (seed 7) through both benchmarks (issue 18).
  add_test(NAME cli.bench_generated_containers COMMAND ${CMAKE_COMMAND} -DDECANT=$<TARGET_FILE:decant>
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/bench_generated -P ${CMAKE_CURRENT_SOURCE_DIR}/bench_generated.cmake)
  set_tests_properties(cli.bench_generated_containers PROPERTIES PASS_REGULAR_EXPRESSION "bench_generated: ok" TIMEOUT 300
    ENVIRONMENT "DECANT_MODEL_DIR=${DECANT_SOURCE_MODEL_DIR}")
endif()
# Help generated from the options' declarations, usage errors, and README's command list.
include(${CMAKE_CURRENT_SOURCE_DIR}/help.cmake)
# The tactile calibration tool on holds recorded by `decant bench tactile --quick --save-lifts`
# (tests/cli/data): the fingertip fit reproduces them within 1 g; bad input names the file and line.
add_test(NAME cli.tactile_calibrate_fingertip COMMAND decant tactile calibrate
  --lifts ${CMAKE_CURRENT_SOURCE_DIR}/data/calibration_lifts.jsonl --out ${CMAKE_CURRENT_BINARY_DIR}/calibration.yaml
  --method fingertip --json)
set_tests_properties(cli.tactile_calibrate_fingertip PROPERTIES
  PASS_REGULAR_EXPRESSION "\"method\":\"fingertip\",\"lifts\":24,.*\"max_error_g\":0\\.")
add_test(NAME cli.tactile_calibrate_bad_line COMMAND decant tactile calibrate
  --lifts ${CMAKE_CURRENT_SOURCE_DIR}/data/calibration_lifts_bad.jsonl --out ${CMAKE_CURRENT_BINARY_DIR}/bad.yaml)
set_tests_properties(cli.tactile_calibrate_bad_line PROPERTIES
  PASS_REGULAR_EXPRESSION "calibration_lifts_bad.jsonl:3: calibration lift: field 'raw_mass_kg' is missing")
add_test(NAME cli.tactile_calibrate_bad_method COMMAND decant tactile calibrate
  --lifts ${CMAKE_CURRENT_SOURCE_DIR}/data/calibration_lifts.jsonl --out ${CMAKE_CURRENT_BINARY_DIR}/x.yaml --method best)
set_tests_properties(cli.tactile_calibrate_bad_method PROPERTIES WILL_FAIL TRUE)
