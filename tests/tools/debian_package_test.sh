#!/usr/bin/env bash
# The Debian package: `cpack -G DEB` from the build, unpacked into a scratch root (dpkg-deb -x,
# no install on this machine): the programs and the CMake package are under usr/, its
# terraluxConfig.cmake resolves for a project outside the tree (the example configures
# against the unpacked root alone), its pkg-config file compiles and links a client, and apt
# would install it here with its dependencies (apt-get --simulate).
#   debian_package_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cpack -G DEB -B "$out/deb" --config "$build/CPackConfig.cmake" > "$out/cpack.log" 2>&1 ||
  { cat "$out/cpack.log"; exit 1; }
deb=$(ls "$out"/deb/terralux_*.deb)
dpkg-deb -x "$deb" "$out/root"
for f in usr/bin/terralux-server usr/bin/terralux usr/bin/terralux-bake \
         usr/lib/cmake/terralux/terraluxConfig.cmake usr/lib/pkgconfig/terralux.pc \
         usr/include/terralux/service/embedded_server.h; do
  [ -e "$out/root/$f" ] || { echo "FAIL: $f not in $(basename "$deb")"; exit 1; }
done
"$out/root/usr/bin/terralux-server" --help > /dev/null
cmake -S "$src/examples/integration-test" -B "$out/example" -G Ninja \
  -DCMAKE_PREFIX_PATH="$out/root/usr" > "$out/configure.log" 2>&1 ||
  { cat "$out/configure.log"; echo "FAIL: terraluxConfig.cmake did not resolve"; exit 1; }
cat > "$out/probe.cpp" <<'CPP'
#include <terralux/client.h>
#include <terralux/version.h>
#include <cstdio>
int main() {
  terralux::client::Client c("127.0.0.1:1", std::chrono::seconds(1));
  std::printf("%s\n", TERRALUX_VERSION);
}
CPP
# shellcheck disable=SC2046
g++ -std=c++20 "$out/probe.cpp" -o "$out/probe" \
  $(PKG_CONFIG_PATH="$out/root/usr/lib/pkgconfig" pkg-config --cflags --libs terralux)
[ "$("$out/probe")" = "$(sed -n 's/^Version: //p' "$out/root/usr/lib/pkgconfig/terralux.pc")" ] ||
  { echo "FAIL: the pkg-config probe's version"; exit 1; }
apt-get install --simulate "$deb" > "$out/apt.log" 2>&1 || { cat "$out/apt.log"; exit 1; }
grep -q "^Inst terralux" "$out/apt.log" || { cat "$out/apt.log"; echo "FAIL: apt would not install it"; exit 1; }
echo "ok: $(basename "$deb"), $(du -h "$deb" | cut -f1)"
