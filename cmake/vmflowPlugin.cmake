# vmflow_add_plugin(NAME SOURCES... [ABI MAJOR.MINOR] [LIBS libs...])
# Builds NAME.so, a vmflow plugin loadable by name (put its folder on VMFLOW_PLUGIN_PATH,
# or install it into VMFLOW_PLUGIN_DIR).
#
# A source written for another ABI must not build into a plugin that misreads its
# arguments: a hook whose signature is not this ABI's (an ABI 1 compute taking positions
# where ABI 2 passes a vm_eval) is an error, as are calls the header does not declare and
# integers made from pointers. ABI says which ABI the sources are written for (the guide's
# "What each ABI minor added"): another major than VMFLOW_ABI_VERSION's, or a newer minor,
# stops the configure with a message saying so, and the header checks it again
# (VM_PLUGIN_ABI_MAJOR, VM_PLUGIN_ABI_MINOR).
function(vmflow_add_plugin name)
  cmake_parse_arguments(P "" "ABI" "LIBS" ${ARGN})
  if(NOT DEFINED VMFLOW_ABI_VERSION)
    message(FATAL_ERROR "vmflow_add_plugin(${name}): VMFLOW_ABI_VERSION is not set: use "
      "find_package(vmflow), which sets it")
  endif()
  string(REPLACE "." ";" have "${VMFLOW_ABI_VERSION}")
  list(GET have 0 have_major)
  list(GET have 1 have_minor)
  if(DEFINED P_ABI)
    if(NOT P_ABI MATCHES "^([0-9]+)\\.([0-9]+)$")
      message(FATAL_ERROR "vmflow_add_plugin(${name}): ABI '${P_ABI}' is not MAJOR.MINOR "
        "(this vmflow has plugin ABI ${VMFLOW_ABI_VERSION})")
    endif()
    set(want_major ${CMAKE_MATCH_1})
    set(want_minor ${CMAKE_MATCH_2})
    if(NOT want_major EQUAL have_major)
      message(FATAL_ERROR "vmflow_add_plugin(${name}): the plugin is written for vmflow "
        "plugin ABI ${P_ABI}, and this vmflow has ABI ${VMFLOW_ABI_VERSION}: another major "
        "version, whose hooks take other arguments. Port its source (docs/plugin-guide.md, "
        "\"From ABI 1 to 2\", says what changes) and say ABI ${VMFLOW_ABI_VERSION}, or "
        "build it against a vmflow of ABI ${want_major}.")
    endif()
    if(want_minor GREATER have_minor)
      message(FATAL_ERROR "vmflow_add_plugin(${name}): the plugin is written for vmflow "
        "plugin ABI ${P_ABI}, newer than this vmflow's ${VMFLOW_ABI_VERSION}: build it "
        "against a newer vmflow")
    endif()
  endif()
  add_library(${name} MODULE ${P_UNPARSED_ARGUMENTS})
  set_target_properties(${name} PROPERTIES PREFIX "" C_VISIBILITY_PRESET hidden)
  target_link_libraries(${name} PRIVATE vmflow::vmflow ${P_LIBS})
  if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${name} PRIVATE -Werror=incompatible-pointer-types
      -Werror=int-conversion -Werror=implicit-function-declaration)
  endif()
  if(DEFINED P_ABI)
    target_compile_definitions(${name} PRIVATE VM_PLUGIN_ABI_MAJOR=${want_major}
      VM_PLUGIN_ABI_MINOR=${want_minor})
  endif()
endfunction()
