# The image-to-navigation loop: renders each video epoch, runs the detector
# with the filter's prediction, hands the corners' angles to the filter as a
# measurement source. The one area that knows fusion, vision and render.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Threads REQUIRED)
add_library(hybridnav_pipeline
  src/airport_scene.cpp
  src/image_video_source.cpp)
add_library(hybridnav::pipeline ALIAS hybridnav_pipeline)
target_include_directories(hybridnav_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hybridnav_pipeline
  PUBLIC hybridnav::fusion hybridnav::vision hybridnav::render opencv_core opencv_videoio
  PRIVATE opencv_imgproc opencv_imgcodecs Threads::Threads)
hybridnav_target_defaults(hybridnav_pipeline)
hybridnav_install_area(hybridnav_pipeline pipeline ${CMAKE_CURRENT_SOURCE_DIR}/include)
