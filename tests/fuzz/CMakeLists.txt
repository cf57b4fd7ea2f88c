# Fuzz targets. Each is always built as a corpus replay (a ctest in the normal suite);
# with VMFLOW_FUZZ=ON and clang, also as a libFuzzer binary (make fuzz).
# vmflow_fuzz_target(NAME INCLUDE_DIR SOURCES...): replay_NAME and fuzz_NAME from
# fuzz_NAME.c and SOURCES, replaying corpus/NAME.
function(vmflow_fuzz_target t inc)
  add_executable(replay_${t} fuzz_${t}.c replay.c ${ARGN})
  add_test(NAME fuzz_replay_${t} COMMAND replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${t})
  add_dependencies(replay_${t} ${VMFLOW_PLUGINS})
  set(targets replay_${t})
  if(VMFLOW_FUZZ)
    add_executable(fuzz_${t} fuzz_${t}.c ${ARGN})
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
    list(APPEND targets fuzz_${t})
  endif()
  foreach(x ${targets})
    target_link_libraries(${x} PRIVATE vmflow)
    target_include_directories(${x} PRIVATE ${inc})
    vmflow_runpath(${x} ../..)
  endforeach()
endfunction()

vmflow_fuzz_target(pipeline ${PROJECT_SOURCE_DIR}/core/src)
vmflow_fuzz_target(state ${PROJECT_SOURCE_DIR}/core/src)
vmflow_fuzz_target(checkpoint ${PROJECT_SOURCE_DIR}/core/src)
# the sweep expander and the sweep.tsv codec: sources of the CLI, not of the library
vmflow_fuzz_target(sweep ${PROJECT_SOURCE_DIR}/core/cli ${PROJECT_SOURCE_DIR}/core/cli/sweep_plan.c
  ${PROJECT_SOURCE_DIR}/core/cli/sweep_table.c)
