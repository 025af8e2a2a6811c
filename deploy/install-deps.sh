#!/usr/bin/env bash
# Installs every Debian 12 package terralux needs to build, test, run and benchmark (GRASS
# and SAGA are the peers of bench/peers.sh; redis-server is for the tests of --redis).
# Idempotent and non-interactive: README, .ci/run and the Dockerfile all call it.
#   deploy/install-deps.sh            build + test dependencies
#   deploy/install-deps.sh --runtime  only what a server binary needs at run time
set -euo pipefail

build_packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates time
  libgtest-dev libgmock-dev libbenchmark-dev
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler
  libopenexr-dev libgeographiclib-dev libgdal-dev gdal-bin liberfa-dev
  libglfw3-dev libepoxy-dev libegl-dev libpng-dev libgl-dev libegl-mesa0 libgl1-mesa-dri xvfb
  python3 python3-grpcio python3-protobuf python3-gdal
  grass-core saga gnuplot-nox python3-yaml clang openssl
  libhiredis-dev redis-server
)
runtime_packages=(
  libgrpc++1.51 libprotobuf32 libopenexr-3-1-30 libgeographiclib23 libgdal32 liberfa1 libhiredis0.14
  ca-certificates
)

packages=("${build_packages[@]}")
if [[ "${1:-}" == "--runtime" ]]; then
  packages=("${runtime_packages[@]}")
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  SUDO="sudo"
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
