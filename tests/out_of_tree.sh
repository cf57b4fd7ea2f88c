#!/usr/bin/env bash
# Install vmflow into a scratch prefix, build the example plugin against it with
# find_package(vmflow), and load it by name through VMFLOW_PLUGIN_PATH; then the same
# against the build tree itself, nothing installed (-Dvmflow_DIR=BUILD_DIR).
# usage: out_of_tree.sh BUILD_DIR SOURCE_DIR
set -eu
B=$(cd "$1" && pwd) S=$(cd "$2" && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cmake --install "$B" --prefix "$T/prefix" >/dev/null
cmake -S "$S/examples/out_of_tree_plugin" -B "$T/plug" -DCMAKE_PREFIX_PATH="$T/prefix" >/dev/null
cmake --build "$T/plug" >/dev/null
export VMFLOW_PLUGIN_PATH="$T/plug"
"$T/prefix/bin/vmflow" plugins line_tension | grep -q Lambda
# the installed binary finds the installed core plugins and the new one
"$T/prefix/bin/vmflow" run "$S/examples/out_of_tree_plugin/example.yaml" -o "$T/out" -q
grep -q '^10,1000,' "$T/out/log.csv"
# against the build tree: its vmflowConfig.cmake points at the source headers and the
# build's libvmflow
cmake -S "$S/examples/out_of_tree_plugin" -B "$T/plug_bt" -Dvmflow_DIR="$B" >/dev/null
cmake --build "$T/plug_bt" >/dev/null
VMFLOW_PLUGIN_PATH="$T/plug_bt" "$B/vmflow" run "$S/examples/out_of_tree_plugin/example.yaml" -o "$T/out_bt" -q
grep -q '^10,1000,' "$T/out_bt/log.csv"
echo "2 passed, 0 failed"
