#!/usr/bin/env bash
# Builds with warnings as errors and runs the whole test suite, then every
# area's tests again under AddressSanitizer and UndefinedBehaviorSanitizer,
# and a bounded run of each fuzz target (scripts/fuzz.sh).
# Assumes scripts/setup.sh has installed the packages.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DHYBRIDNAV_WERROR=ON >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

# ---- hardening: sanitizers on every area, bounded fuzzing -------------------
# Every area's tests (fusion, vision, render, app, pipeline; the long statistical ones
# excluded by label) again under AddressSanitizer and UndefinedBehaviorSanitizer,
# the renderer on OSMesa and EGL (llvmpipe) included; scripts/lsan.supp holds
# the leak suppressions for Mesa's and LLVM's process-lifetime allocations.
# Then each libFuzzer target for FUZZ_SECONDS (default 30) from its seed corpus.
# -O1 -g1 (line tables only): the sanitizers' reports keep their file and
# line, and the build, CI's longest step, is shorter than at -O2 -g.
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DHYBRIDNAV_WERROR=ON -DHYBRIDNAV_SANITIZE=ON -DHYBRIDNAV_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j"$jobs" --target hybridnav_fusion_tests hybridnav_vision_tests hybridnav_render_tests \
  hybridnav_app_tests hybridnav_pipeline_tests hybridnav
# The tests that launch the program with mpirun (tests/app/test_campaign.cpp)
# run in the build above only: Open MPI leaks at exit, partly from its plugins
# that it unloads (no module name for lsan.supp to match).
mpirun_tests='mpirun -np 2|killed halfway|campaign bad input|over 2 ranks|slurm_campaign'
ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions="$PWD/scripts/lsan.supp":print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -L '^(fusion|vision|render|app|pipeline)$' \
  -E "$mpirun_tests"
bash scripts/fuzz.sh "${FUZZ_SECONDS:-30}"
# ---- end of hardening block ---------------------------------------------------

# --- Installed tree and the example consumer (samples/consumer) ------------
# cmake --install puts the program, the assets, the libraries, their headers
# and the CMake package under a fresh prefix; samples/consumer is configured,
# built and run against it, and the installed program runs on its own assets.
install_work=$(mktemp -d)
cmake --install build --prefix "$install_work/prefix" >/dev/null
cmake -S samples/consumer -B "$install_work/consumer" -DCMAKE_PREFIX_PATH="$install_work/prefix" >/dev/null
cmake --build "$install_work/consumer" -j"$jobs"
"$install_work/consumer/consumer" tests/data/lfbo_frames/frames/000620.png
"$install_work/consumer/consumer_render"
# The installed program reads the installed scenario (renamed here), not the source tree's.
sed -i 's/^name: lfbo_approach$/name: installed_assets/' "$install_work/prefix/share/hybridnav/assets/scenarios/lfbo_approach.yaml"
(cd "$install_work" && env -u HYBRIDNAV_ASSETS prefix/bin/hybridnav run --out run --quiet --set run.duration_s=5)
grep -q '^name: installed_assets$' "$install_work/run/config_used.yaml"
rm -rf "$install_work"
# --- end of the installed-tree block ----------------------------------------
