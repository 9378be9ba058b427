# `decant models generate` end to end (issue 18):
#   cmake -DDECANT=PATH -DWORK=DIR -P models_generate.cmake
# 24 containers of every family go to WORK/a/containers/, `decant models check --dir WORK/a` loads
# them; the same command into WORK/b gives byte-identical files; generating into WORK/a again is
# refused (exit 2) without overwriting; --family mug names the same files as --family all does;
# the example in DOCS (docs/model_formats.md) is what the generator writes today.
foreach(var DECANT WORK DOCS)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "models_generate.cmake: give -D${var}=...")
  endif()
endforeach()
file(REMOVE_RECURSE "${WORK}")

function(run expect_exit expect_output)
  execute_process(COMMAND "${DECANT}" ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code STREQUAL "${expect_exit}" OR NOT "${out}${err}" MATCHES "${expect_output}")
    message(FATAL_ERROR "`decant ${ARGN}` exited ${code} (expected ${expect_exit}), output:\n${out}${err}\n"
                        "expected to match: ${expect_output}")
  endif()
  message(STATUS "decant ${ARGN}: ${out}${err}")
endfunction()

run(0 "wrote 24 containers \\(family all, seed 5\\)" models generate --family all --seed 5 --count 24 --out "${WORK}/a")
run(0 "all 24 models in .* are valid" models check --dir "${WORK}/a")
run(0 "wrote 24 containers" models generate --family all --seed 5 --count 24 --out "${WORK}/b")
file(GLOB files RELATIVE "${WORK}/a/containers" "${WORK}/a/containers/*.yaml")
list(LENGTH files n)
if(NOT n EQUAL 24)
  message(FATAL_ERROR "expected 24 files, found ${n}: ${files}")
endif()
foreach(f ${files})
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${WORK}/a/containers/${f}" "${WORK}/b/containers/${f}"
                  RESULT_VARIABLE differ)
  if(differ)
    message(FATAL_ERROR "${f} differs between two runs of the same command")
  endif()
endforeach()
foreach(family cup mug stemmed_glass bottle pourer carton jug kettle jar bowl tray plate)
  if(NOT EXISTS "${WORK}/a/containers/${family}_5_0.yaml" AND NOT EXISTS "${WORK}/a/containers/${family}_5_1.yaml")
    file(GLOB any "${WORK}/a/containers/${family}_5_*.yaml")
    if(NOT any)
      message(FATAL_ERROR "no ${family} among the generated containers")
    endif()
  endif()
endforeach()
run(2 "argument '--out': '.*cup_5_0.yaml' exists; files are never overwritten"
    models generate --family all --seed 5 --count 24 --out "${WORK}/a")
run(0 "wrote 2 containers" models generate --family mug --seed 5 --count 2 --out "${WORK}/c")
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${WORK}/a/containers/mug_5_1.yaml" "${WORK}/c/containers/mug_5_1.yaml"
                RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "mug_5_1.yaml differs between --family all and --family mug")
endif()
run(0 "wrote 1 containers" models generate --family stemmed_glass --seed 0 --count 1 --out "${WORK}/d")
file(READ "${WORK}/d/containers/stemmed_glass_0_0.yaml" example)
file(READ "${DOCS}" docs)
string(FIND "${docs}" "${example}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${DOCS}'s example is not what `decant models generate --family stemmed_glass --seed 0 "
                      "--count 1` writes now; replace it with:\n${example}")
endif()
file(REMOVE_RECURSE "${WORK}")
message(STATUS "models_generate: ok")
