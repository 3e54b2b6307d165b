# The runway corner detector, pixel-to-angle measurements, detector evaluation
# against ground truth and parameter tuning. Knows OpenCV and geometry only.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
file(GLOB hybridnav_vision_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hybridnav_vision ${hybridnav_vision_sources})
add_library(hybridnav::vision ALIAS hybridnav_vision)
target_include_directories(hybridnav_vision PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hybridnav_vision PUBLIC hybridnav::geometry Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs)
hybridnav_target_defaults(hybridnav_vision)
hybridnav_install_area(hybridnav_vision vision ${CMAKE_CURRENT_SOURCE_DIR}/include)
