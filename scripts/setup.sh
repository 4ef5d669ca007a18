#!/usr/bin/env bash
# Installs the Debian 12 packages tvcbf builds, tests and runs with.
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config clang libclang-rt-14-dev
  libeigen3-dev libfcl-dev libccd-dev
  nlohmann-json3-dev libcli11-dev libyaml-cpp-dev
  liburdfdom-dev liborocos-kdl-dev libkdl-parser-dev libmujoco-dev
  libassimp-dev libqhull-dev libtinyxml2-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-numpy python3-matplotlib python3-dev pybind11-dev python3-pybind11 python3-pytest
  python3-pandas python3-distributed  # optional (tvcbf.sweep, docs/cluster.md): the core and the CLI do not need them
  nodejs chromium
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm (the viewer's build, cmake/viewer.cmake): Debian's package, unless the
# installed nodejs already brings it (NodeSource's nodejs does, and conflicts with it).
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
echo "setup: all packages present"
