# One shared object per plugin, named for it, all in <build>/plugins (the core looks there
# because libvmflow sits one level up). Folders are plugin kinds.
include(${PROJECT_SOURCE_DIR}/cmake/vmflowPlugin.cmake)
set(VMFLOW_PLUGINS "" CACHE INTERNAL "")
function(vmflow_core_plugin name src)
  vmflow_add_plugin(${name} ${src} ${ARGN})
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${VMFLOW_BUILD_PLUGIN_DIR})
  install(TARGETS ${name} LIBRARY DESTINATION ${VMFLOW_PLUGIN_INSTALL_DIR})
  set(VMFLOW_PLUGINS ${VMFLOW_PLUGINS} ${name} CACHE INTERNAL "")
endfunction()

vmflow_core_plugin(area_perimeter energy/area_perimeter.c)
vmflow_core_plugin(substrate dissipation/substrate.c)
vmflow_core_plugin(periodic boundary/periodic.c)
vmflow_core_plugin(euler integrator/euler.c)
vmflow_core_plugin(vtk observer/vtk.c)
vmflow_core_plugin(state observer/state.c)
vmflow_core_plugin(log observer/log.c)
