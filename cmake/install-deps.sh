#!/usr/bin/env bash
# Installs the Debian 12 packages steadyfeed builds, tests and benchmarks with. Run as root.
# Installs nothing when everything is already there, so it is cheap to call before every build.
# chromium: the plot tests render the SVG in a real browser (headless) as well as rsvg-convert.
set -euo pipefail
packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libyaml-cpp-dev libfmt-dev libgtest-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev liborocos-kdl-dev
  librsvg2-bin chromium zlib1g-dev python3 clang libclang-rt-14-dev clang-format
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
