#!/bin/sh
# Installs the build in $1 into a fresh prefix, then builds tests/install/consumer against it twice,
# with find_package(rtwave) and with pkg-config, and runs both. The consumer sees the installed
# headers only: rtwave's source tree is not on its include path.
set -eu
build=$1
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "${TMPDIR:-/tmp}/rtwave-consumer.XXXXXX")
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
test -f "$work/prefix/include/rtwave/rtwave.h"
if find "$work/prefix/include" -name '*.cpp' | grep -q .; then echo "sources installed"; exit 1; fi
cmake -S "$here/consumer" -B "$work/cmake" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log"
cmake --build "$work/cmake" > "$work/build.log"
test -f "$work/prefix/share/rtwave/programs/pathtracer.wgsl"
"$work/cmake/consumer" "$work/cmake.png" /usr/share/assimp/models/glTF2/BoxTextured-glTF/BoxTextured.gltf "$work/box.png"
PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" c++ -O1 -o "$work/pkg-consumer" "$here/consumer/main.cpp" \
  $(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs rtwave)
"$work/pkg-consumer" "$work/pkg.png"
"$work/prefix/bin/rtwave" render triangle --size 16x16 -o "$work/cli.png"
