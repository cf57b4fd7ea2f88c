# An energy plugin built outside the vmflow tree against an installed vmflow:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/vmflow/prefix && cmake --build build
#   VMFLOW_PLUGIN_PATH=$PWD/build vmflow run example.yaml
cmake_minimum_required(VERSION 3.18)
project(line_tension_plugin LANGUAGES C)
find_package(vmflow 0.3 REQUIRED)
vmflow_add_plugin(line_tension line_tension.c ABI 2.3)
