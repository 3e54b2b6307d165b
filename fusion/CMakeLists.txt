add_library(hybridnav_fusion
  src/earth.cpp
  src/trajectory.cpp
  src/imu.cpp
  src/allan.cpp
  src/ins.cpp
  src/simulation.cpp
  src/evaluation.cpp
  src/montecarlo.cpp
  src/run_record.cpp
  src/gnss_ephemeris.cpp
  src/gnss_files.cpp
  src/gnss.cpp
  src/error_state.cpp
  src/error_dynamics.cpp
  src/ekf.cpp
  src/pseudorange_model.cpp
  src/wheel_speed.cpp
  src/video_model.cpp
  src/corner_error_model.cpp
  src/video_source.cpp
  src/measurement.cpp
  src/simulated_sources.cpp
  src/hybrid_filter.cpp)
add_library(hybridnav::fusion ALIAS hybridnav_fusion)
target_include_directories(hybridnav_fusion PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(Threads REQUIRED)
target_link_libraries(hybridnav_fusion
  PUBLIC hybridnav::geometry Eigen3::Eigen
  PRIVATE GeographicLib::GeographicLib Threads::Threads)
hybridnav_target_defaults(hybridnav_fusion)
hybridnav_install_area(hybridnav_fusion fusion ${CMAKE_CURRENT_SOURCE_DIR}/include)
