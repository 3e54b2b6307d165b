#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (AddressSanitizer and
# UndefinedBehaviorSanitizer) into build-fuzz/, seeds each corpus from
# assets/ and tests/data, and fuzzes each target for SECONDS, one after the
# other. Prints the executions of each; exits 1 if a target found a crash,
# a leak or a time-out (the input is kept in build-fuzz/artifacts/TARGET/).
#   scripts/fuzz.sh [SECONDS_PER_TARGET (default 30)] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_rinex fuzz_yuma fuzz_scenario fuzz_prior fuzz_params fuzz_image)
build=build-fuzz

CC=clang CXX=clang++ cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHYBRIDNAV_FUZZ=ON \
  -DHYBRIDNAV_BUILD_TESTS=OFF -DHYBRIDNAV_BUILD_BENCHMARKS=OFF -DHYBRIDNAV_BUILD_RENDER=OFF >/dev/null
cmake --build "$build" -j"$(nproc)" --target "${targets[@]}" fuzz_image_seeds >/dev/null

seed() {  # seed TARGET FILE...
  local dir="$build/corpus/$1"
  shift
  mkdir -p "$dir"
  for f in "$@"; do cp -n "$f" "$dir/"; done
}
status=0
for target in "${targets[@]}"; do
  case $target in
    fuzz_rinex) seed "$target" tests/data/gnss/*.rnx ;;
    fuzz_yuma) seed "$target" tests/data/gnss/*.alm ;;
    fuzz_scenario) seed "$target" assets/scenarios/*.yaml assets/runways/*.yaml assets/cameras/*.yaml ;;
    fuzz_prior) seed "$target" tests/data/fuzz/prior_* ;;
    fuzz_params) seed "$target" assets/detector/*.yaml tests/data/fuzz/params_*.yaml ;;
    fuzz_image)
      mkdir -p "$build/corpus/$target"
      "$build/bin/fuzz_image_seeds" "$build/corpus/$target" tests/data/lfbo_frames/frames/*.png \
        tests/data/lfbo_rollout_*/frames/*.png ;;
    *) echo "fuzz.sh: unknown target $target" >&2; exit 2 ;;
  esac
  mkdir -p "$build/artifacts/$target"
  log="$build/artifacts/$target/fuzz.log"
  # A scenario loads an aerodrome and an ephemeris file: 4 KiB covers the
  # shipped scenarios; images up to 64 KiB keep the detector fast.
  max_len=4096
  [ "$target" = fuzz_image ] && max_len=65536
  if ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
     "$build/bin/$target" "$build/corpus/$target" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2560 \
       -max_len="$max_len" -artifact_prefix="$build/artifacts/$target/" -print_final_stats=1 >"$log" 2>&1; then
    result=ok
  else
    result="FOUND A PROBLEM (see $log)"
    status=1
  fi
  runs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  echo "fuzz: $target: ${runs:-?} executions in ${seconds} s: $result"
done
exit $status
