#!/usr/bin/env bash
# Smoke run of the libFuzzer targets: configures and builds build/fuzz if needed, then runs each
# target for N seconds (default 30), one after the other. Seeds come from tests/fuzz/seeds/<target>/
# and, for fuzz_gcode and fuzz_program (both read G-code after a settings byte), a few files of
# the shared corpus next to the repository (skipped if absent).
# New corpus entries and crash files go under build/fuzz/fuzz-work/, never into the repository.
# Exits non-zero if any target reports a crash, a leak, a timeout or an out-of-memory.
#
#   tests/fuzz/run_smoke.sh        # 30 s per target
#   tests/fuzz/run_smoke.sh 600    # 10 min per target
set -u

seconds="${1:-30}"
script_dir="$(cd "$(dirname "$0")" && pwd)"
source_dir="$(cd "$script_dir/../.." && pwd)"
build_dir="${STEADYFEED_FUZZ_BUILD_DIR:-$source_dir/build/fuzz}"
work_dir="$build_dir/fuzz-work"
shared_corpus="$script_dir/../../../shared/corpus"
targets=(fuzz_gcode fuzz_config fuzz_path fuzz_program)

# A handful of small, varied files of the shared corpus (relative to it).
gcode_corpus_files=(
  "hostile/gcode-parser/special-fields.gcode"
  "hostile/gcode-parser/spaces.gcode"
  "hostile/linuxcnc/zero_length_move.ngc"
  "hostile/linuxcnc/bad/bad-arc.small.metric.center-format.ngc"
  "hostile/Printrun/quicktest.gcode"
  "hostile/Printrun/PCB-milling-and-(comment).gcode"
  "arcs/gcode-parser/circle-inch.gcode"
  "arcs/linuxcnc/full_xz.ngc"
  "arcs/linuxcnc/arc-arc-sawtooth.ngc"
  "arcs/klipper/gcode_arcs.test"
  "arcs/gcode-rs/reprap_cnc.gcode"
  "other/klipper/move.gcode"
  "other/gcode-preview/mach3.gcode"
  "hostile/gcode-rs/_gcodeLexer_samples.ngc"
)

if [[ ! -f "$build_dir/build.ninja" ]]; then
  CC="${CC:-clang}" CXX="${CXX:-clang++}" cmake -S "$source_dir" -B "$build_dir" -G Ninja \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTEADYFEED_BUILD_FUZZERS=ON \
    -DSTEADYFEED_BUILD_TESTS=OFF -DSTEADYFEED_BUILD_APPS=OFF \
    "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined" || exit 2
fi
cmake --build "$build_dir" --target "${targets[@]}" -- -j2 || exit 2

export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
status=0
for target in "${targets[@]}"; do
  exe="$(find "$build_dir" -type f -name "$target" -perm -u+x | head -n 1)"
  if [[ -z "$exe" ]]; then
    echo "run_smoke: $target was not built" >&2
    status=1
    continue
  fi
  corpus="$work_dir/$target/corpus"
  artifacts="$work_dir/$target/artifacts"
  mkdir -p "$corpus" "$artifacts"
  seeds=("$script_dir/seeds/$target")
  extra=()
  [[ -f "$script_dir/$target.dict" ]] && extra+=(-dict="$script_dir/$target.dict")
  if [[ "$target" == fuzz_gcode || "$target" == fuzz_program ]]; then
    if [[ -d "$shared_corpus" ]]; then
      # libFuzzer takes seed directories, so link the chosen files into a scratch directory.
      shared_seeds="$work_dir/$target/shared-seeds"
      rm -rf "$shared_seeds" && mkdir -p "$shared_seeds"
      i=0
      for f in "${gcode_corpus_files[@]}"; do
        if [[ -f "$shared_corpus/$f" ]]; then
          ln -s "$(cd "$(dirname "$shared_corpus/$f")" && pwd)/$(basename "$f")" \
            "$shared_seeds/$i"
          i=$((i + 1))
        fi
      done
      seeds+=("$shared_seeds")
    else
      echo "run_smoke: no shared corpus at $shared_corpus; using the repository seeds only"
    fi
    [[ "$target" == fuzz_program ]] && extra+=(-dict="$script_dir/fuzz_gcode.dict")
    extra+=(-max_len=8192)
  elif [[ "$target" == fuzz_path ]]; then
    # Up to about 130 points at once; from the tiny seeds alone the length limit would grow slowly.
    extra+=(-max_len=400 -len_control=0)
  fi
  timeout=25
  # A windowed G2 plan can take 15 s under the sanitizers (findings/fuzz_program-1.txt).
  [[ "$target" == fuzz_program ]] && timeout=90
  echo "== $target: ${seconds}s"
  log="$work_dir/$target/last-run.log"
  (cd "$artifacts" && "$exe" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout="$timeout" \
    -print_final_stats=1 -artifact_prefix="$artifacts/" "${extra[@]}" \
    "$corpus" "${seeds[@]}") >"$log" 2>&1
  rc=$?
  grep -E "(DONE|stat::number_of_executed_units|stat::peak_rss_mb)" "$log" || true
  if [[ $rc -ne 0 ]]; then
    echo "run_smoke: $target FAILED (exit $rc); log $log, artifacts in $artifacts" >&2
    grep -m 5 -E "finding|ERROR|SUMMARY" "$log" >&2 || true
    status=1
  fi
done
exit $status
