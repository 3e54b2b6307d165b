# The app library: scenario loading, result files and the subcommands; the
# only place that wires the areas together.
add_library(hybridnav_app
  app/src/config.cpp
  app/src/scenario_loader.cpp
  app/src/domain_randomization.cpp
  app/src/results.cpp
  app/src/commands.cpp
  app/src/report.cpp
  app/src/sensor_report.cpp
  app/src/image_video.cpp
  app/src/arguments.cpp
  app/src/camera_loader.cpp
  app/src/render_command.cpp
  app/src/plots.cpp
  app/src/detector_params.cpp
  app/src/eval_command.cpp
  app/src/photo_labels.cpp
  app/src/detect_command.cpp
  app/src/export_command.cpp
  app/src/run_checks.cpp
  app/src/replay.cpp
  app/src/parallel.cpp
  app/src/campaign.cpp)
add_library(hybridnav::app ALIAS hybridnav_app)
target_include_directories(hybridnav_app PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/app/include>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hybridnav_app PUBLIC hybridnav::fusion hybridnav::vision yaml-cpp)
target_compile_definitions(hybridnav_app PRIVATE HYBRIDNAV_SOURCE_ASSETS="${PROJECT_SOURCE_DIR}/assets")
hybridnav_target_defaults(hybridnav_app)
hybridnav_install_area(hybridnav_app app ${CMAKE_CURRENT_SOURCE_DIR}/app/include)
# MPI (optional): montecarlo, eval-detector and tune spread over the ranks of
# an MPI job (parallel.cpp); without it they run in one process. Only the C
# API is used (Debian's VTK also pulls in MPI::MPI_C).
# -DHYBRIDNAV_MPI=OFF builds without it even where it is installed (Debian's
# VTK needs MPI found, so CMAKE_DISABLE_FIND_PACKAGE_MPI would lose the renderer).
set(have_mpi OFF)
if(HYBRIDNAV_MPI)
  enable_language(C)
  find_package(MPI COMPONENTS C)
  if(MPI_C_FOUND)
    set(have_mpi ON)
  endif()
endif()
if(have_mpi)
  target_link_libraries(hybridnav_app PRIVATE MPI::MPI_C)
  target_compile_definitions(hybridnav_app PRIVATE HYBRIDNAV_HAVE_MPI=1)
else()
  target_compile_definitions(hybridnav_app PRIVATE HYBRIDNAV_HAVE_MPI=0)
endif()
set(HYBRIDNAV_HAVE_MPI ${have_mpi} PARENT_SCOPE)
# `hybridnav render` (render_command.cpp) when the renderer is built.
if(TARGET hybridnav::render)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
  target_link_libraries(hybridnav_app PRIVATE hybridnav::render hybridnav::pipeline opencv_core opencv_imgproc
                                              opencv_imgcodecs)
  target_compile_definitions(hybridnav_app PRIVATE HYBRIDNAV_HAVE_RENDER=1)
else()
  target_compile_definitions(hybridnav_app PRIVATE HYBRIDNAV_HAVE_RENDER=0)
endif()

add_executable(hybridnav hybridnav/main.cpp)
target_link_libraries(hybridnav PRIVATE hybridnav::app)
hybridnav_target_defaults(hybridnav)
# Where an installed program finds its assets (main.cpp): the data folder
# relative to the program's own folder; the version and commit of --version.
file(RELATIVE_PATH hybridnav_assets_from_bin "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_DATADIR}/hybridnav/assets")
target_compile_definitions(hybridnav PRIVATE HYBRIDNAV_ASSETS_FROM_BIN="${hybridnav_assets_from_bin}")
set(hybridnav_version_header ${CMAKE_CURRENT_BINARY_DIR}/generated/hybridnav_version.hpp)
add_custom_target(hybridnav_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${hybridnav_version_header}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/hybridnav_version.cmake
  BYPRODUCTS ${hybridnav_version_header}
  COMMENT "hybridnav version and commit")
add_dependencies(hybridnav hybridnav_version)
target_include_directories(hybridnav PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Campaign records and manifests carry the version and commit (campaign.cpp).
add_dependencies(hybridnav_app hybridnav_version)
target_include_directories(hybridnav_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
install(TARGETS hybridnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# A labelled photograph set (JPEG, LabelMe, LARD CSV) from a rendered
# sequence, for eval-detector --images (docs/detector.md, "Photographs").
add_executable(hybridnav_photo_set tools/photo_set.cpp)
target_link_libraries(hybridnav_photo_set PRIVATE hybridnav::vision opencv_imgcodecs)
hybridnav_target_defaults(hybridnav_photo_set)
