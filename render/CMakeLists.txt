# The offscreen renderer: VTK scene of the airport, camera from the shared
# geometry types, ground-truth projections. Knows VTK and geometry only.
# Debian's VTK::ChartsCore pulls in VTK::mpi, whose MPI::MPI_C target needs
# the C language (find_package(MPI COMPONENTS C) fails without it).
enable_language(C)
set(hybridnav_vtk_components
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonTransforms
  RenderingCore RenderingOpenGL2 IOImage
  ChartsCore RenderingContext2D RenderingContextOpenGL2 RenderingFreeType)
find_package(VTK 9.1 REQUIRED COMPONENTS ${hybridnav_vtk_components})
# The installed package finds the same components for its users.
set(HYBRIDNAV_VTK_COMPONENTS "${hybridnav_vtk_components}" PARENT_SCOPE)
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_library(HYBRIDNAV_OSMESA_LIBRARY NAMES OSMesa OSMesa16 OSMesa32 REQUIRED)
find_path(HYBRIDNAV_OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)

add_library(hybridnav_render
  src/offscreen_context.cpp
  src/scene.cpp
  src/ground_truth.cpp
  src/renderer.cpp
  src/headless_window.cpp
  src/conditions.cpp
  src/plots.cpp)
add_library(hybridnav::render ALIAS hybridnav_render)
target_include_directories(hybridnav_render PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(hybridnav_render SYSTEM PRIVATE ${HYBRIDNAV_OSMESA_INCLUDE_DIR})
# Link order matters: libOSMesa must come before libOpenGL/libGLX (pulled in
# by VTK), so that the GL 1.x functions VTK calls directly resolve to Mesa's
# shared dispatch (which serves OSMesa and EGL Mesa contexts alike) rather than
# to glvnd, which knows no OSMesa context and would give black frames.
target_link_libraries(hybridnav_render
  PUBLIC hybridnav::geometry Eigen3::Eigen ${HYBRIDNAV_OSMESA_LIBRARY} OpenGL::EGL
  PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::CommonMath
          VTK::RenderingCore VTK::RenderingOpenGL2 VTK::IOImage VTK::ChartsCore VTK::RenderingContext2D
          VTK::RenderingContextOpenGL2 VTK::RenderingFreeType ${CMAKE_DL_LIBS})
# The program must export glXGetProcAddressARB (defined in offscreen_context.cpp)
# so that GLEW, inside VTK, finds it before glvnd's.
target_link_options(hybridnav_render INTERFACE "LINKER:--export-dynamic-symbol=glXGetProcAddressARB")
hybridnav_target_defaults(hybridnav_render)
hybridnav_install_area(hybridnav_render render ${CMAKE_CURRENT_SOURCE_DIR}/include)
vtk_module_autoinit(TARGETS hybridnav_render MODULES VTK::RenderingCore VTK::RenderingOpenGL2
  VTK::RenderingContextOpenGL2 VTK::RenderingFreeType)
