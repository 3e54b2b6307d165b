# An example project using an installed hybridnav:
#   cmake -S samples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build-consumer && build-consumer/consumer <image>
cmake_minimum_required(VERSION 3.25)
project(hybridnav_consumer LANGUAGES CXX)

find_package(hybridnav 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hybridnav::fusion hybridnav::vision)

# The renderer's target links (VTK, OSMesa, EGL) from the installed package too.
add_executable(consumer_render render_check.cpp)
target_link_libraries(consumer_render PRIVATE hybridnav::render)
