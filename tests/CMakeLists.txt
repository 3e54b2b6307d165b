# Catch2 tests per area: tests/<area>/test_*.cpp form hybridnav_<area>_tests;
# tests/<area>/long_*.cpp (statistical and multi-hour runs) form
# hybridnav_<area>_long_tests, labelled "<area>_long" (not run under the sanitizers).
include(Catch)
add_library(hybridnav_catch_main OBJECT catch_main.cpp)
target_link_libraries(hybridnav_catch_main PUBLIC Catch2::Catch2)
hybridnav_target_defaults(hybridnav_catch_main)

function(hybridnav_add_test_area area)
  cmake_parse_arguments(ARG "" "" "LIBRARIES" ${ARGN})
  file(GLOB fast CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/test_*.cpp)
  file(GLOB long CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/long_*.cpp)
  foreach(kind fast long)
    if(NOT ${kind})
      continue()
    endif()
    if(kind STREQUAL "fast")
      set(target hybridnav_${area}_tests)
      set(labels ${area})
    else()
      set(target hybridnav_${area}_long_tests)
      # One label: catch_discover_tests flattens a list. ctest -L/-LE take
      # regular expressions, so -LE long excludes these and -L fusion keeps them.
      set(labels "${area}_long")
    endif()
    add_executable(${target} ${${kind}} $<TARGET_OBJECTS:hybridnav_catch_main>)
    target_link_libraries(${target} PRIVATE Catch2::Catch2 ${ARG_LIBRARIES})
    target_compile_definitions(${target} PRIVATE HYBRIDNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 HYBRIDNAV_BINARY_DIR="${PROJECT_BINARY_DIR}")
    hybridnav_target_defaults(${target})
    catch_discover_tests(${target} PROPERTIES LABELS "${labels}" TEST_PREFIX "${area}: ")
  endforeach()
endfunction()

hybridnav_add_test_area(fusion LIBRARIES hybridnav::fusion GeographicLib::GeographicLib)
hybridnav_add_test_area(vision LIBRARIES hybridnav::vision)
if(TARGET hybridnav::app)
  hybridnav_add_test_area(app LIBRARIES hybridnav::app)
  # The exit-code tests run the program itself.
  foreach(target hybridnav_app_tests hybridnav_app_long_tests)
    if(TARGET ${target} AND TARGET hybridnav)
      add_dependencies(${target} hybridnav)
      target_compile_definitions(${target} PRIVATE HYBRIDNAV_PROGRAM="$<TARGET_FILE:hybridnav>")
    endif()
  endforeach()
  # The campaign tests launch the program with mpirun (test_campaign.cpp).
  target_compile_definitions(hybridnav_app_tests PRIVATE HYBRIDNAV_HAVE_MPI=$<BOOL:${HYBRIDNAV_HAVE_MPI}>
                                                         HYBRIDNAV_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
if(TARGET hybridnav::render)
  hybridnav_add_test_area(render LIBRARIES hybridnav::render)
endif()
if(TARGET hybridnav::pipeline AND TARGET hybridnav::app)
  hybridnav_add_test_area(pipeline LIBRARIES hybridnav::pipeline hybridnav::app)
endif()
