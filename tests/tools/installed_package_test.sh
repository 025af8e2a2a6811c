#!/usr/bin/env bash
# terralux as another project sees it: `cmake --install` into a scratch prefix, then
# examples/integration-test (outside this build tree) found with find_package(terralux) against
# that prefix only, built, and its GoogleTest suite run: an embedded server in its process,
# a lightmap, a stream, an edit seen by a watch.
#   installed_package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cmake --install "$build" --prefix "$out/prefix" > "$out/install.log" || { cat "$out/install.log"; exit 1; }
for f in lib/cmake/terralux/terraluxConfig.cmake include/terralux/service/embedded_server.h \
         include/terralux/client.h include/terralux/v1/terralux.pb.h include/terralux/version.h \
         lib/libterralux_service.a bin/terralux-server; do
  [ -e "$out/prefix/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
# Nothing of this tree's own build may be needed: the example sees only the prefix.
if grep -rq "$build" "$out/prefix/lib/cmake/terralux"; then
  echo "FAIL: the installed package names the build tree"; exit 1
fi
cmake -S "$src/examples/integration-test" -B "$out/example" -G Ninja \
  -DCMAKE_PREFIX_PATH="$out/prefix" > "$out/configure.log" 2>&1 || { cat "$out/configure.log"; exit 1; }
cmake --build "$out/example" > "$out/build.log" 2>&1 || { cat "$out/build.log"; exit 1; }
ctest --test-dir "$out/example" --output-on-failure
echo ok
