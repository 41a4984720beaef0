#!/usr/bin/env bash
# Owns: the install test: `cmake --install` of this build into a scratch prefix, then the example consumer
# (examples/consumer, a C++-only project) configured with find_package(silodem), built and run; the installed
# binary and the installed Python package work from the prefix. Usage: install_consumer.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
test -x "$work/prefix/bin/silodem"
test -f "$work/prefix/lib/cmake/silodem/silodemConfig.cmake"
test -f "$work/prefix/include/silodem/core/config.hpp"
pydir=$(ls -d "$work"/prefix/lib/python3*/dist-packages)
test -f "$pydir/silodem/__init__.py"
"$work/prefix/bin/silodem" --version | head -1 | grep -q '^silodem '
cmake -S "$src/examples/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release >/dev/null
# The consumer declares only CXX, and finding the package enabled no other language (a C compiler in its cache
# would mean something ran a C probe, as FindHDF5 does).
grep -Eq '^project\([^)]*LANGUAGES CXX\)' "$src/examples/consumer/CMakeLists.txt"
if grep -q '^CMAKE_C_COMPILER:' "$work/consumer/CMakeCache.txt"; then
  echo "find_package(silodem) enabled C in a C++-only consumer" >&2
  exit 1
fi
cmake --build "$work/consumer" -j2 >/dev/null
out=$("$work/consumer/silodem_consumer" "$src/configs/quick.toml")
echo "$out"
echo "$out" | grep -q 'W = 40, D = 14, N = 2150'
# The installed package imports with Debian's python3 from the prefix alone.
PYTHONPATH="$pydir" /usr/bin/python3 -c "import silodem, silodem.figures, silodem.fits; print('python package', silodem.__version__)"
echo "install + consumer: ok"
