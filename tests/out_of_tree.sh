#!/usr/bin/env bash
# Install vmflow into a scratch prefix, build the example plugin against it with
# find_package(vmflow), and load it by name through VMFLOW_PLUGIN_PATH; then the same
# against the build tree itself, nothing installed (-Dvmflow_DIR=BUILD_DIR); then sources
# of another plugin ABI, which must not build.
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

# A source of another ABI never becomes a plugin that misreads its arguments.
abi=$("$B/vmflow" --version | sed -n 's/.*(plugin ABI \([0-9.]*\)).*/\1/p')
O=$S/tests/data/abi1_plugin
fail() { echo "FAIL: $*"; sed 's/^/  | /' "$T/log" | tail -15; exit 1; }
# an ABI 1 source (compute taking positions) fails to compile, naming the hook and the
# argument ABI 2 passes instead
cmake -S "$O" -B "$T/old" -Dvmflow_DIR="$B" >"$T/log" 2>&1 || fail "configure of the ABI 1 source"
cmake --build "$T/old" >"$T/log" 2>&1 && fail "an ABI 1 source built"
grep -q "incompatible-pointer-types" "$T/log" && grep -q "desc.compute" "$T/log" &&
	grep -q "const vm_eval \*" "$T/log" || fail "the ABI 1 build's error does not say why"
[ ! -e "$T/old/old_tension.so" ] || fail "an ABI 1 source left a plugin"
# saying so in vmflow_add_plugin(... ABI 1.4) stops the configure, pointing at the guide
cmake -S "$O" -B "$T/old14" -Dvmflow_DIR="$B" -DOLD_ABI=1.4 >"$T/log" 2>&1 && fail "ABI 1.4 configured"
tr -s ' \n' ' ' <"$T/log" | grep -q "written for vmflow plugin ABI 1.4, and this vmflow has ABI $abi: another major version.*From ABI 1 to 2" ||
	fail "ABI 1.4 message"
# a newer minor than this vmflow's, likewise; a malformed one is named
cmake -S "$O" -B "$T/new" -Dvmflow_DIR="$B" -DOLD_ABI=${abi%.*}.99 >"$T/log" 2>&1 && fail "ABI ${abi%.*}.99 configured"
tr -s ' \n' ' ' <"$T/log" | grep -q "written for vmflow plugin ABI ${abi%.*}.99, newer than this vmflow's $abi" ||
	fail "newer minor message"
cmake -S "$O" -B "$T/bad" -Dvmflow_DIR="$B" -DOLD_ABI=two >"$T/log" 2>&1 && fail "ABI two configured"
grep -q "ABI 'two' is not MAJOR.MINOR" "$T/log" || fail "malformed ABI message"
# without CMake: the header itself refuses a source that says another major
printf '#include "vmflow/plugin.h"\n' >"$T/any.c"
cc -c -DVM_PLUGIN_ABI_MAJOR=1 -I"$S/core/include" "$T/any.c" -o "$T/any.o" >"$T/log" 2>&1 && fail "the header took ABI major 1"
grep -q "written for another vmflow plugin ABI major version" "$T/log" || fail "the header's message"
cc -c -DVM_PLUGIN_ABI_MAJOR=${abi%.*} -DVM_PLUGIN_ABI_MINOR=99 -I"$S/core/include" "$T/any.c" -o "$T/any.o" >"$T/log" 2>&1 && fail "the header took ABI minor 99"
grep -q "written for a newer vmflow plugin ABI minor version" "$T/log" || fail "the header's minor message"
cc -c -DVM_PLUGIN_ABI_MAJOR=${abi%.*} -DVM_PLUGIN_ABI_MINOR=${abi#*.} -I"$S/core/include" "$T/any.c" -o "$T/any.o" >"$T/log" 2>&1 ||
	fail "the header refused its own ABI"
echo "3 passed, 0 failed"
