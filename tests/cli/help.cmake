# The command line's help and usage errors (CLI11, issue 17 item 7): every command answers --help
# (and the word `help`) with help generated from its options' declarations and exits 0; unknown
# options, commands and bad values exit 2 naming the argument; README's command list names exactly
# the commands and options --help shows. Included from tests/cli/CMakeLists.txt after
# service_cli.cmake (decant_cli_expect).

decant_cli_expect(cli.help 0 "Usage: decant \\[OPTIONS\\] \\[SUBCOMMAND\\].*Subcommands:.*serve.*plan.*models" --help)
decant_cli_expect(cli.help_word 0 "Usage: decant \\[OPTIONS\\] \\[SUBCOMMAND\\]" help)
decant_cli_expect(cli.help_plan_word 0 "Usage: decant plan .*Subcommands:.*grasp.*spreading" plan help)
decant_cli_expect(cli.help_plan_path 0 "Usage: decant plan path \\[OPTIONS\\].*--scene FILE\\|NAME REQUIRED.*--method M"
  plan path --help)
decant_cli_expect(cli.help_report_grasp 0 "Usage: decant report grasp.*--parameters P1,P2,... REQUIRED" report grasp --help)
decant_cli_expect(cli.help_store_prune 0 "Usage: decant store prune.*--older-than SECONDS.*--keep N" store prune --help)
decant_cli_expect(cli.help_tactile_calibrate 0 "--method M:\\{seed,fingertip\\}.*default seed" tactile calibrate --help)
decant_cli_expect(cli.help_serve 0 "Usage: decant serve.*--config FILE.*--workers N" serve --help)
decant_cli_expect(cli.help_models_check 0 "Usage: decant models check.*--dir DIR" models check --help)
decant_cli_expect(cli.help_models_generate 0
  "Usage: decant models generate.*--family NAME REQUIRED.*--seed S REQUIRED.*--count N REQUIRED.*--out DIR REQUIRED"
  models generate --help)
decant_cli_expect(cli.generate_unknown_family 2
  "argument '--family': unknown family 'teapot'; expects cup, mug, stemmed_glass, .*, plate or all"
  models generate --family teapot --seed 1 --count 2 --out x)
decant_cli_expect(cli.generate_count_zero 2 "argument '--count': expects an integer in 1..10000, got '0'"
  models generate --family cup --seed 1 --count 0 --out x)
decant_cli_expect(cli.generate_count_absurd 2 "argument '--count': expects an integer in 1..10000, got '1000000'"
  models generate --family cup --seed 1 --count 1000000 --out x)
decant_cli_expect(cli.generate_seed_sign 2 "argument '--seed': expects a non-negative integer, got '-3'"
  models generate --family cup --seed -3 --count 2 --out x)
decant_cli_expect(cli.generate_needs_out 2 "argument '--out': is required"
  models generate --family cup --seed 1 --count 2)
decant_cli_expect(cli.generate_out_unwritable 2 "argument '--out': cannot create '/proc/decant_no/containers'"
  models generate --family cup --seed 1 --count 2 --out /proc/decant_no)
decant_cli_expect(cli.no_arguments 2 "Usage: decant")
decant_cli_expect(cli.unknown_command_named 2 "unknown command 'frobnicate'; expects serve, plan" frobnicate)
decant_cli_expect(cli.plan_needs_planner 2 "argument 'plan': expects a planner: grasp, pour, path, regrasp or spreading" plan)
decant_cli_expect(cli.plan_path_option_elsewhere 2 "argument '--method': unknown option of `decant plan grasp`"
  plan grasp --scene iiwa14_default --method ompl)
decant_cli_expect(cli.store_needs_store 2 "argument '--store': is required" store stats)
decant_cli_expect(cli.tactile_method_member 2 "argument '--method': best not in \\{seed,fingertip\\}"
  tactile calibrate --lifts x.jsonl --out x.yaml --method best)
if(DECANT_BUILD_BENCHMARKS)
  decant_cli_expect(cli.help_bench 0 "Usage: decant bench .*Subcommands:.*ik.*experience.*service" bench --help)
  decant_cli_expect(cli.help_bench_experience 0 "--entries N.*--poison N.*--queries N.*--seed S.*--quick.*--json FILE"
    bench experience --help)
  decant_cli_expect(cli.help_bench_cmaes 0 "--runs R.*--seed S .*\\(default 0\\)" bench cmaes --help)
  decant_cli_expect(cli.bench_needs_benchmark 2 "argument 'bench': expects a benchmark: ik, collision, cmaes" bench)
  decant_cli_expect(cli.bench_unknown_benchmark 2 "unknown benchmark 'frobnicate'" bench frobnicate)
  decant_cli_expect(cli.bench_unknown_option_named 2
    "decant bench cmaes: argument '--frobnicate': unknown option of `decant bench cmaes`" bench cmaes --frobnicate)
  decant_cli_expect(cli.bench_positive 2 "argument '--samples': expects a positive integer, got '0'" bench ik --samples 0)
  decant_cli_expect(cli.bench_seed_sign 2 "argument '--seed': expects a non-negative integer, got '-1'"
    bench warmstart --seed -1)
endif()

# README's command list against --help, both ways (tests/cli/readme_commands.py).
set(readme_skip)
if(NOT DECANT_BUILD_BENCHMARKS)
  set(readme_skip --skip bench)
endif()
add_test(NAME cli.readme_commands
  COMMAND ${DECANT_PYTHON} ${CMAKE_CURRENT_LIST_DIR}/readme_commands.py $<TARGET_FILE:decant> ${PROJECT_SOURCE_DIR}/README.md
          ${readme_skip})
set_tests_properties(cli.readme_commands PROPERTIES PASS_REGULAR_EXPRESSION "readme_commands: ok" TIMEOUT 120)
