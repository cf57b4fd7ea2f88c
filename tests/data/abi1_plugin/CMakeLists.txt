# An ABI 1 plugin, unported (tests/out_of_tree.sh): its build must fail, saying why.
# OLD_ABI, when set, is the ABI its CMakeLists says it is written for.
cmake_minimum_required(VERSION 3.18)
project(old_tension LANGUAGES C)
find_package(vmflow 0.3 REQUIRED)
if(DEFINED OLD_ABI)
  vmflow_add_plugin(old_tension old_tension.c ABI ${OLD_ABI})
else()
  vmflow_add_plugin(old_tension old_tension.c)
endif()
