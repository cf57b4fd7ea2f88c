# libvmflow: mesh, geometry, T1s, config, plugin loading, run loop. Shared, so that the
# CLI, the tests and every plugin use one copy of the core.
# src/ is the table of contents: config/ (the pipeline file), run/ (a run and its loop),
# tissue/ (mesh, geometry, T1s), io/ (files in and out), base/ (codes, clock, generator)
file(GLOB_RECURSE VMFLOW_CORE_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
add_library(vmflow SHARED ${VMFLOW_CORE_SRC})
add_library(vmflow::vmflow ALIAS vmflow)
target_include_directories(vmflow PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(vmflow PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vmflow PRIVATE PkgConfig::YAML PkgConfig::CJSON Threads::Threads ${CMAKE_DL_LIBS}
  PUBLIC m)
target_compile_definitions(vmflow PRIVATE
  VMFLOW_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_PREFIX}/${VMFLOW_PLUGIN_INSTALL_DIR}")
set_target_properties(vmflow PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

add_executable(vmflow_cli cli/vmflow.c cli/sweep.c cli/sweep_plan.c cli/sweep_table.c)
target_link_libraries(vmflow_cli PRIVATE vmflow PkgConfig::CJSON)
target_compile_definitions(vmflow_cli PRIVATE VMFLOW_VERSION="${PROJECT_VERSION}"
  VMFLOW_SOURCE_WORKFLOW="${PROJECT_SOURCE_DIR}/workflow"
  VMFLOW_INSTALL_WORKFLOW="${CMAKE_INSTALL_FULL_DATADIR}/vmflow/workflow")
set_target_properties(vmflow_cli PROPERTIES OUTPUT_NAME vmflow
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# next to libvmflow in the build tree, bin/ beside lib/ when installed
vmflow_runpath(vmflow_cli . ../${CMAKE_INSTALL_LIBDIR})

install(TARGETS vmflow EXPORT vmflowTargets LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS vmflow_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# the Snakefile `vmflow sweep expand` points at (found beside the binary, as plugins are)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/workflow/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vmflow/workflow)
install(DIRECTORY include/vmflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
