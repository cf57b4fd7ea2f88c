# Benchmarks print figures; they are never part of the test suite.
add_executable(vmflow_bench bench_step.c)
target_link_libraries(vmflow_bench PRIVATE vmflow)
target_include_directories(vmflow_bench PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
# the developed states it steps from: bench/make_scenes.sh makes them there (make bench)
target_compile_definitions(vmflow_bench PRIVATE VMFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VMFLOW_SCENES_DIR="${CMAKE_BINARY_DIR}/scenes")
set_target_properties(vmflow_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
vmflow_runpath(vmflow_bench .)

# speed against accuracy: every integrator's error, cost and stability limit
add_executable(vmflow_accuracy accuracy.c)
target_link_libraries(vmflow_accuracy PRIVATE vmflow)
target_include_directories(vmflow_accuracy PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_compile_definitions(vmflow_accuracy PRIVATE VMFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(vmflow_accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
vmflow_runpath(vmflow_accuracy .)

# the friction factor's orderings compared on one state: fill, refresh flops, ageing (the
# plugin's order.c and the files below it compiled in, so each method can be called)
set(VMFLOW_FRICTION_DIR ${PROJECT_SOURCE_DIR}/plugins/dissipation/friction)
add_executable(vmflow_orderings orderings.c ${VMFLOW_FRICTION_DIR}/order.c
  ${VMFLOW_FRICTION_DIR}/matrix.c ${VMFLOW_FRICTION_DIR}/symbolic.c
  ${VMFLOW_FRICTION_DIR}/subtrees.c)
target_link_libraries(vmflow_orderings PRIVATE vmflow ${CHOLMOD_LIBRARY} m)
target_include_directories(vmflow_orderings PRIVATE ${PROJECT_SOURCE_DIR}/core/src
  ${CHOLMOD_INCLUDE_DIR})
set_target_properties(vmflow_orderings PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
vmflow_runpath(vmflow_orderings .)

# what the cores read from memory, on one thread and on several: the ceiling of a streaming
# pass's gain from threads on this machine
find_package(Threads REQUIRED)
add_executable(vmflow_membw membw.c)
target_link_libraries(vmflow_membw PRIVATE Threads::Threads)
set_target_properties(vmflow_membw PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
