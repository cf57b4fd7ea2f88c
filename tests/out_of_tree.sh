#!/usr/bin/env bash
# Install vmflow into a scratch prefix, build the example plugin against it with
# find_package(vmflow), and load it by name through VMFLOW_PLUGIN_PATH.
# usage: out_of_tree.sh BUILD_DIR SOURCE_DIR
set -eu
B=$1 S=$2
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
echo "1 passed, 0 failed"
