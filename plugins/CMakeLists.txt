# One shared object per plugin, named for it, all in <build>/plugins (the core looks there
# because libvmflow sits one level up). Folders are plugin kinds.
include(${PROJECT_SOURCE_DIR}/cmake/vmflowPlugin.cmake)
set(VMFLOW_PLUGINS "" CACHE INTERNAL "")
function(vmflow_core_plugin name src)
  vmflow_add_plugin(${name} ${src} ${ARGN})
  # no run path (CMakeLists.txt): whatever loads a plugin has loaded libvmflow already
  set_target_properties(${name} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${VMFLOW_BUILD_PLUGIN_DIR})
  install(TARGETS ${name} LIBRARY DESTINATION ${VMFLOW_PLUGIN_INSTALL_DIR})
  set(VMFLOW_PLUGINS ${VMFLOW_PLUGINS} ${name} CACHE INTERNAL "")
endfunction()

vmflow_core_plugin(area_perimeter energy/area_perimeter.c)
vmflow_core_plugin(substrate dissipation/substrate.c)
vmflow_core_plugin(periodic boundary/periodic.c)
vmflow_core_plugin(euler integrator/euler.c)
# heun and rk4: one explicit Runge-Kutta engine, two tableaus
vmflow_core_plugin(heun integrator/explicit_rk.c)
target_compile_definitions(heun PRIVATE VM_RK_HEUN)
vmflow_core_plugin(rk4 integrator/explicit_rk.c)
vmflow_core_plugin(bs32 integrator/bs32.c)
# vtk compresses its binary arrays with zlib
find_package(ZLIB REQUIRED)
vmflow_core_plugin(vtk observer/vtk.c LIBS ZLIB::ZLIB)
vmflow_core_plugin(state observer/state.c)
vmflow_core_plugin(log observer/log.c)
vmflow_core_plugin(active_nematic force/active_nematic.c)
vmflow_core_plugin(brownian force/brownian.c)
vmflow_core_plugin(self_propulsion force/self_propulsion.c)
vmflow_core_plugin(channel boundary/channel.c)
vmflow_core_plugin(stripe boundary/stripe.c)
# internal and mixed share one solver path (CHOLMOD, dissipation/friction/: friction.h
# has its layers, README.md the cost model); substrate never links it
set(VMFLOW_FRICTION_SOURCES plugin.c solve.c checkpoint.c policy.c cost.c change.c update.c
    refresh.c order.c refactorize.c symbolic.c supernodal.c matrix.c subtrees.c dense.c reach.c)
list(TRANSFORM VMFLOW_FRICTION_SOURCES PREPEND dissipation/friction/)
# no fused multiply-adds in the dense kernels (their AVX-512F set would have them, GCC
# fusing a * b + c where the target allows): every vector unit the same factor bits
set_source_files_properties(dissipation/friction/dense.c PROPERTIES COMPILE_OPTIONS
  -ffp-contract=off)
vmflow_core_plugin(internal ${VMFLOW_FRICTION_SOURCES} LIBS ${CHOLMOD_LIBRARY})
target_compile_definitions(internal PRIVATE VM_FRICTION_INTERNAL)
vmflow_core_plugin(mixed ${VMFLOW_FRICTION_SOURCES} LIBS ${CHOLMOD_LIBRARY})
foreach(p internal mixed)
  target_include_directories(${p} PRIVATE ${CHOLMOD_INCLUDE_DIR})
endforeach()
vmflow_core_plugin(msd observer/msd.c)
# mean_velocity and angles track cells over their window alike (observer/cell_track.h)
vmflow_core_plugin(mean_velocity observer/mean_velocity.c observer/cell_track.c)
vmflow_core_plugin(angles observer/angles.c observer/cell_track.c)
vmflow_core_plugin(profiles observer/profiles.c)
vmflow_core_plugin(correlations observer/correlations.c)
# render is the only plugin that links cairo (drawing); its PNGs it deflates itself, zlib
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
vmflow_core_plugin(render observer/render.c observer/png_rgb.c LIBS PkgConfig::CAIRO ZLIB::ZLIB)
# h5 is the only plugin that links libhdf5
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
vmflow_core_plugin(h5 observer/h5.c LIBS PkgConfig::HDF5)
