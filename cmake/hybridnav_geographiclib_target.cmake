# GeographicLib::GeographicLib from the variables of Debian's FindGeographicLib
# module, which defines no imported target. Included by the build and by the
# installed package configuration, so both name the same target.
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  target_include_directories(GeographicLib::GeographicLib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(GeographicLib::GeographicLib INTERFACE ${GeographicLib_LIBRARIES})
endif()
