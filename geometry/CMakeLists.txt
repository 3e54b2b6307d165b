# The small set of types shared by every area: rotations, frames, camera and
# runway geometry, and the measurement structs that vision hands to fusion.
add_library(hybridnav_geometry INTERFACE)
add_library(hybridnav::geometry ALIAS hybridnav_geometry)
target_include_directories(hybridnav_geometry INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                     $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hybridnav_geometry INTERFACE Eigen3::Eigen)
target_compile_features(hybridnav_geometry INTERFACE cxx_std_20)
hybridnav_install_area(hybridnav_geometry geometry ${CMAKE_CURRENT_SOURCE_DIR}/include)
