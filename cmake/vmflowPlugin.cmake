# vmflow_add_plugin(NAME SOURCES... [LIBS libs...])
# Builds NAME.so, a vmflow plugin loadable by name (put its folder on VMFLOW_PLUGIN_PATH,
# or install it into VMFLOW_PLUGIN_DIR).
function(vmflow_add_plugin name)
  cmake_parse_arguments(P "" "" "LIBS" ${ARGN})
  add_library(${name} MODULE ${P_UNPARSED_ARGUMENTS})
  set_target_properties(${name} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
  target_link_libraries(${name} PRIVATE vmflow::vmflow ${P_LIBS})
endfunction()
