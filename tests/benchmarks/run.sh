#!/bin/sh
# Configures and builds the benchmark binary in build/bench-kdl, then prints the steadyfeed vs
# Orocos KDL table (issue 8) with the machine it ran on. Extra arguments go to compare.py
# (for example --repetitions 9, --interleave, --save results.json).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build="$root/build/bench-kdl"

cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DSTEADYFEED_BUILD_BENCHMARKS=ON -DSTEADYFEED_BUILD_TESTS=OFF -DSTEADYFEED_BUILD_APPS=OFF >/dev/null
cmake --build "$build" --target steadyfeed_bench -j2

echo "Machine: $(nproc) cores, $(lscpu | grep 'Model name' | sed 's/Model name:[[:space:]]*//')"
echo "Commit:  $(git -C "$root" rev-parse --short HEAD)"
echo
python3 "$here/compare.py" --binary "$build/tests/benchmarks/steadyfeed_bench" "$@"
