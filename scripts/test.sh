#!/usr/bin/env bash
# Builds with warnings as errors and runs the whole test suite, then the
# fusion tests again under AddressSanitizer and UndefinedBehaviorSanitizer.
# Assumes scripts/setup.sh has installed the packages.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DHYBRIDNAV_WERROR=ON >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

# Sanitizers: fusion tests only (the long statistical tests are excluded by label).
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHYBRIDNAV_WERROR=ON -DHYBRIDNAV_SANITIZE=ON \
  -DHYBRIDNAV_BUILD_BENCHMARKS=OFF -DHYBRIDNAV_BUILD_PROGRAM=OFF -DHYBRIDNAV_BUILD_RENDER=OFF >/dev/null
cmake --build build-asan -j"$jobs" --target hybridnav_fusion_tests
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j"$jobs" -L fusion -LE long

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
