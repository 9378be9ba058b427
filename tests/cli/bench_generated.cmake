# The benchmarks on generated containers (issue 18): 24 containers of every family (seed 7, a test
# seed: below 1000) run through `decant bench success` and `decant bench planners` with --models;
# both finish (exit 0), the sources they cannot use listed with why.
#   cmake -DDECANT=PATH -DWORK=DIR -P bench_generated.cmake
foreach(var DECANT WORK)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "bench_generated.cmake: give -D${var}=...")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")

function(run expect_output)
  execute_process(COMMAND "${DECANT}" ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code STREQUAL "0" OR NOT "${out}${err}" MATCHES "${expect_output}")
    message(FATAL_ERROR "`decant ${ARGN}` exited ${code}, output:\n${out}${err}\nexpected to match: ${expect_output}")
  endif()
  message(STATUS "decant ${ARGN}: ok")
endfunction()

run("wrote 24 containers" models generate --family all --seed 7 --count 24 --out "${WORK}")
run("\"containers\": \\[.*\"name\": \"[a-z_]+_7_[0-9]+\", \"role\": \"source\", \"feasible_scenes\": [1-9]"
    bench success --models "${WORK}" --trials 6 --episodes 1)
run("\"planners\": \\[" bench planners --models "${WORK}" --situations 6)
file(REMOVE_RECURSE "${WORK}")
message(STATUS "bench_generated: ok")
