#!/usr/bin/env bash
# CTest: install the engine from BUILD into a fresh prefix, build this folder's program against it
# with find_package(ibsph), run it, and run it with walls whose corners coincide (exit 2 expected).
#   run_install_test.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
source_dir=$1 build_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$source_dir/tests/install_example" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
"$work/build/cavity_against_the_api" "$work/out"
test -s "$work/out/run.json" && test -s "$work/out/fluid.npy"
set +e
"$work/build/cavity_against_the_api" "$work/out2" corners 2> "$work/corners.txt"
status=$?
set -e
cat "$work/corners.txt"
test "$status" -eq 2 || { echo "expected exit 2 for coincident corners, got $status"; exit 1; }
grep -q "particles coincide: id" "$work/corners.txt"
test ! -e "$work/out2"
echo "install example: built against the installed package, ran, refused coincident corners"
