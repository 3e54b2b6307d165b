# libFuzzer targets (clang only): every reader of outside input, built with
# AddressSanitizer and UndefinedBehaviorSanitizer (HYBRIDNAV_FUZZ adds
# -fsanitize=fuzzer-no-link,address,undefined to every hybridnav target).
# scripts/fuzz.sh builds them, seeds their corpora from assets/ and tests/data
# and runs each for a bounded time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HYBRIDNAV_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

function(hybridnav_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  hybridnav_target_defaults(${name})
endfunction()

hybridnav_add_fuzzer(fuzz_rinex hybridnav::fusion)
hybridnav_add_fuzzer(fuzz_yuma hybridnav::fusion)
hybridnav_add_fuzzer(fuzz_image hybridnav::vision)
hybridnav_add_fuzzer(fuzz_scenario hybridnav::app)
hybridnav_add_fuzzer(fuzz_prior hybridnav::app)
hybridnav_add_fuzzer(fuzz_params hybridnav::app)

# Small PNG and JPEG seeds for fuzz_image from the stored rendered frames (a
# full frame takes the detector ~100 ms, too slow to fuzz).
add_executable(fuzz_image_seeds fuzz_image_seeds.cpp)
target_link_libraries(fuzz_image_seeds PRIVATE hybridnav::vision)
hybridnav_target_defaults(fuzz_image_seeds)
