# The Check suite, run by ctest. Each test_*.c is one executable and one ctest.
# A TIMEOUT here is a hang's limit for a loaded CI runner, never a speed: at least three
# times what the test takes on a loaded two-core machine under ctest -j2 (package 380 s,
# docs 460 s there), so that a slower runner does not time out a test that works
# (tests/README.md, "Waiting for another process").
pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check)
add_library(vmflow_testhelpers STATIC helpers.c)
target_link_libraries(vmflow_testhelpers PUBLIC vmflow PkgConfig::CHECK PkgConfig::CJSON Threads::Threads)
target_include_directories(vmflow_testhelpers PUBLIC ${PROJECT_SOURCE_DIR}/core/src)

file(GLOB VMFLOW_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
foreach(src ${VMFLOW_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vmflow_testhelpers)
  vmflow_runpath(${name} ..)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES
    ENVIRONMENT "VMFLOW_SOURCE_DIR=${PROJECT_SOURCE_DIR};VMFLOW_BUILD_DIR=${CMAKE_BINARY_DIR};CK_DEFAULT_TIMEOUT=300"
    TIMEOUT 600)
  add_dependencies(${name} ${VMFLOW_PLUGINS})
endforeach()
# test_physics reads and forces the friction plugin's decisions through its accounts
# (plugins/dissipation/friction/state_head.h), whose ordering methods are CHOLMOD's numbers
target_include_directories(test_physics PRIVATE ${CHOLMOD_INCLUDE_DIR})

# Deliberately broken plugins for the loader's error paths (never on the search path).
foreach(bad nosym newabi badmajor oldabi abi20 abi23 prepctx prepold rnginit nocompute failinit prescribed nanforce freebox say readback channel24 atonly)
  add_library(test_${bad} MODULE plugins/${bad}.c)
  target_link_libraries(test_${bad} PRIVATE vmflow)
  set_target_properties(test_${bad} PROPERTIES PREFIX "" OUTPUT_NAME ${bad}
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
  add_dependencies(test_plugins test_${bad})
  add_dependencies(test_observers test_${bad})
  add_dependencies(test_physics test_${bad})
  add_dependencies(test_tangles test_${bad})
endforeach()

add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME out_of_tree_plugin COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME hostile_plugins COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_plugins.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# an allocator that fails on purpose, preloaded into runs by tests/oom_sweep.sh
add_library(failalloc MODULE failalloc.c)
set_target_properties(failalloc PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(failalloc PRIVATE ${CMAKE_DL_LIBS})
add_dependencies(test_plugins failalloc)
add_test(NAME oom_sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/oom_sweep.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(oom_sweep PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
add_test(NAME hostile_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_run.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# every way a run ends: exit code, status, stopped_by, closing line, and --resume after it
add_test(NAME endings COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/endings.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
# the core's layers include forwards only (core/src/base/base.h)
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers.sh ${PROJECT_SOURCE_DIR})
# the friction plugin's files call only down their layers (the table in friction.h)
add_test(NAME friction_layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/friction_layers.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
add_test(NAME runpath COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runpath.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(cli out_of_tree_plugin runpath hostile_plugins hostile_run endings PROPERTIES TIMEOUT 600)
add_test(NAME plots COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plots.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${VMFLOW_PYTHON}")
set_tests_properties(plots PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
# every shipped config with every observer: run, stop, resume, restart observers at a
# stage boundary; files complete, states loadable, summary keys measured or null with a reason
add_test(NAME outputs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outputs.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(outputs PROPERTIES TIMEOUT 600)
# --threads N: its values, the count recorded, resumed on another count, the same bits
# the shell harness (lib.sh): its temporary folder survives signals to just-started processes
add_test(NAME harness COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/harness.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(harness PROPERTIES TIMEOUT 120)
# the dense kernels on each vector unit: no FMA, each as wide as its unit, the same bytes
add_test(NAME simd COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/simd.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(simd PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
add_test(NAME threads COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/threads.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(threads PROPERTIES TIMEOUT 600)
add_test(NAME resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(resume PROPERTIES TIMEOUT 900)
# links, locks and reuse of run folders; damaged and forged checkpoints
add_test(NAME run_folder COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/folder.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(run_folder PROPERTIES TIMEOUT 600)

add_subdirectory(fuzz)
add_test(NAME sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# hostile sweeps: metacharacters in every name, the seed, round-trips, collisions, the cap
add_test(NAME sweep_hostile COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep_hostile.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(sweep_hostile PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# the same tiny sweep as SLURM jobs on a one-node SLURM brought up on localhost (needs root)
add_test(NAME slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# the Python package, pip-installed into a venv in the build tree, its pytest suite and
# the tutorial notebook (tests/python.sh)
add_test(NAME python COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${VMFLOW_PYTHON}")
set_tests_properties(python PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# make package: the .deb unpacked into a scratch root runs a pipeline from there
add_test(NAME package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR} "${VMFLOW_PYTHON}")
set_tests_properties(package PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77)
# tools/campaign.sh: a queued campaign of the tiny sweep, paused, resumed, harvested
add_test(NAME campaign COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(campaign PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
# tools/campaign.sh harvest and tools/campaign_table.py with a run that failed at the watchdog
add_test(NAME campaign_harvest COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/campaign_harvest.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(campaign_harvest PROPERTIES TIMEOUT 300)
# bench/scaling.py, the large-tissue harness, on 20 x 20 and 30 x 30 boxes for two steps:
# its tables' columns are numbers that agree with each other (never a timing)
add_test(NAME scaling COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scaling.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(scaling PROPERTIES TIMEOUT 300)
# every fenced block of README.md and docs/*.md run or checked for what it is, with the
# shortening stated beside it (tests/docs.py)
if(VMFLOW_PYTHON)
  add_test(NAME docs COMMAND ${VMFLOW_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/docs.py ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs PROPERTIES TIMEOUT 1800)
else()
  add_test(NAME docs COMMAND sh -c "echo 'SKIP: no python3 with numpy, matplotlib and yaml'; exit 77")
  set_tests_properties(docs PROPERTIES SKIP_RETURN_CODE 77)
endif()
