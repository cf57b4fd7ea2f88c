cmake_minimum_required(VERSION 3.18)
project(vmflow VERSION 0.3.0 DESCRIPTION "vertex-model simulations of epithelial flows"
        LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS ON)   # POSIX and GNU extensions: dladdr, open_memstream, getopt_long
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "build type" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3 -DNDEBUG")

option(VMFLOW_WERROR "treat warnings as errors (on in CI)" OFF)
option(VMFLOW_ASAN "build with AddressSanitizer" OFF)
option(VMFLOW_UBSAN "build with UndefinedBehaviorSanitizer" OFF)
option(VMFLOW_TESTS "build the Check test suite" ON)
option(VMFLOW_FUZZ "build the libFuzzer targets (needs clang)" OFF)

# messages are built with snprintf into bounded buffers on purpose: truncation is safe
add_compile_options(-Wall -Wextra -Wshadow -Wno-unused-parameter)
# sqrt never sets errno and no code reads floating-point exception flags: lets the
# compiler keep sqrt inline and vectorize loops with selects (the geometry pass)
add_compile_options(-fno-math-errno -fno-trapping-math)
# calls inside libvmflow go straight to their target, not through the PLT
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-semantic-interposition)
endif()
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-format-truncation)
endif()
if(VMFLOW_FUZZ)
  # coverage for libFuzzer in the library and plugins too, not only in the targets
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(VMFLOW_WERROR)
  add_compile_options(-Werror)
endif()
if(VMFLOW_ASAN)
  add_compile_options(-fsanitize=address -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address)
endif()
if(VMFLOW_UBSAN)
  add_compile_options(-fsanitize=undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=undefined)
endif()

include(GNUInstallDirs)
# Run paths: a binary finds libvmflow through $ORIGIN alone, in the build tree as when
# installed (set per target: VMFLOW_RUNPATH below). CMake's own build-tree run path is
# absolute and, when a library is linked by its full path, ends in an empty entry, which
# the loader takes as the working directory: any libcjson.so.1 there would be loaded.
# Plugins and libvmflow carry none: libvmflow is already loaded when a plugin is, and the
# rest come from the system's folders. tests/runpath.sh reads every ELF file with readelf.
set(CMAKE_BUILD_WITH_INSTALL_RPATH ON)
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH OFF)
set(CMAKE_INSTALL_RPATH "")
# vmflow_runpath(TARGET REL...): run path entries $ORIGIN/REL (REL "." for $ORIGIN itself)
function(vmflow_runpath target)
  set(rp "")
  foreach(rel ${ARGN})
    if(rel STREQUAL ".")
      list(APPEND rp "$ORIGIN")
    else()
      list(APPEND rp "$ORIGIN/${rel}")
    endif()
  endforeach()
  set_target_properties(${target} PROPERTIES INSTALL_RPATH "${rp}")
endfunction()
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
# the run's threads (core/src/base/pool.c)
set(THREADS_PREFER_PTHREAD_FLAG ON)
find_package(Threads REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)

# The versions, each written once: the release in project() above, the plugin ABI in
# core/include/vmflow/plugin.h (VM_ABI_MAJOR, VM_ABI_MINOR), read from there. Both are
# exported: vmflow --version prints them, the CMake package sets vmflow_VERSION and
# VMFLOW_ABI_VERSION, and vmflow_add_plugin checks a plugin's ABI against the latter.
file(STRINGS ${PROJECT_SOURCE_DIR}/core/include/vmflow/plugin.h abi_lines
  REGEX "^#define VM_ABI_(MAJOR|MINOR) [0-9]+$")
string(REGEX REPLACE ".*VM_ABI_MAJOR ([0-9]+).*" "\\1" abi_major "${abi_lines}")
string(REGEX REPLACE ".*VM_ABI_MINOR ([0-9]+).*" "\\1" abi_minor "${abi_lines}")
if(NOT abi_major MATCHES "^[0-9]+$" OR NOT abi_minor MATCHES "^[0-9]+$")
  message(FATAL_ERROR "cannot read VM_ABI_MAJOR and VM_ABI_MINOR from core/include/vmflow/plugin.h")
endif()
set(VMFLOW_ABI_VERSION "${abi_major}.${abi_minor}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS core/include/vmflow/plugin.h)

set(VMFLOW_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/vmflow/plugins")
# the build tree mirrors the install tree: lib next to plugins/
set(VMFLOW_BUILD_PLUGIN_DIR "${CMAKE_BINARY_DIR}/plugins")

# an interpreter with numpy, matplotlib and PyYAML for the plot tools' tests
set(VMFLOW_PYTHON "" CACHE STRING "python3 with numpy, matplotlib and yaml")
if(NOT VMFLOW_PYTHON)
  foreach(py /usr/bin/python3 python3)
    execute_process(COMMAND ${py} -c "import numpy, matplotlib, yaml" RESULT_VARIABLE rc
      OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(VMFLOW_PYTHON ${py} CACHE STRING "python3 with numpy, matplotlib and yaml" FORCE)
      break()
    endif()
  endforeach()
endif()

add_subdirectory(core)
add_subdirectory(plugins)
if(VMFLOW_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)

# ---- install and package config: find_package(vmflow) for out-of-tree plugins ----
include(CMakePackageConfigHelpers)
install(EXPORT vmflowTargets NAMESPACE vmflow:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmflow)
# (written to install/: the build tree's own vmflowConfig.cmake is below)
configure_package_config_file(cmake/vmflowConfig.cmake.in
  ${CMAKE_BINARY_DIR}/install/vmflowConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmflow
  PATH_VARS VMFLOW_PLUGIN_INSTALL_DIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/vmflowConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/install/vmflowConfig.cmake ${CMAKE_BINARY_DIR}/vmflowConfigVersion.cmake
  cmake/vmflowPlugin.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vmflow)

# ---- the build tree as a package too: find_package(vmflow) with -Dvmflow_DIR=<build>
# builds a plugin against an uninstalled vmflow (the targets exported from here, the
# headers of the source tree, the plugins folder of the build tree) ----
export(EXPORT vmflowTargets NAMESPACE vmflow:: FILE ${CMAKE_BINARY_DIR}/vmflowTargets.cmake)
configure_file(cmake/vmflowConfigBuildTree.cmake.in ${CMAKE_BINARY_DIR}/vmflowConfig.cmake @ONLY)

# ---- what a user needs beside the programs: the experiments (share/vmflow/configs, the
# study's sweeps under it, their relative base: paths intact), the documentation and the
# figures it shows (share/doc/vmflow), and the licence as Debian's copyright file ----
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vmflow/configs
  FILES_MATCHING PATTERN "*.yaml")
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME copyright)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs)

# ---- make package: a .deb (CPack). The tree is relocatable: the executable finds
# libvmflow through RPATH $ORIGIN/../lib, libvmflow its plugins next to itself
# (lib/vmflow/plugins, found with dladdr) ----
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME vmflow)
set(CPACK_PACKAGE_VENDOR "vmflow")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_CONTACT "vmflow maintainers <vmflow@invalid>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Depends: from the libraries the binaries link (dpkg-shlibdeps, which finds the package's
# own libvmflow in its staging tree: the plugins carry no run path to it)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS "usr/${CMAKE_INSTALL_LIBDIR}")
include(CPack)
