# Compiler warnings and sanitizers live on INTERFACE targets that every
# hybridnav target links privately; no global flags.
add_library(hybridnav_warnings INTERFACE)
add_library(hybridnav::warnings ALIAS hybridnav_warnings)
target_compile_options(hybridnav_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
  -Wcast-align -Wunused -Woverloaded-virtual -Wconversion -Wno-sign-conversion
  -Wnull-dereference -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
if(HYBRIDNAV_WERROR)
  target_compile_options(hybridnav_warnings INTERFACE -Werror)
endif()

add_library(hybridnav_sanitizers INTERFACE)
add_library(hybridnav::sanitizers ALIAS hybridnav_sanitizers)
if(HYBRIDNAV_SANITIZE)
  # GCC 12 reports false -Wmaybe-uninitialized positives inside libstdc++
  # (std::regex, used by Catch2) when the sanitizers instrument the code.
  target_compile_options(hybridnav_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
    -Wno-maybe-uninitialized)
  target_link_options(hybridnav_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

if(HYBRIDNAV_FUZZ)
  # libFuzzer's coverage instrumentation on every hybridnav target (the fuzz
  # executables add -fsanitize=fuzzer for libFuzzer's main), with the
  # sanitizers that turn a memory or arithmetic error into a finding.
  target_compile_options(hybridnav_sanitizers INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g)
  target_link_options(hybridnav_sanitizers INTERFACE -fsanitize=address,undefined)
endif()

# Common settings for every project target.
function(hybridnav_target_defaults target)
  target_compile_features(${target} PUBLIC cxx_std_20)
  # Build settings only: an installed library does not carry them to its users.
  target_link_libraries(${target} PRIVATE $<BUILD_INTERFACE:hybridnav::warnings> $<BUILD_INTERFACE:hybridnav::sanitizers>)
endfunction()
