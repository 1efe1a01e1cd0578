# An engine embedding vxp: finds the installed package and links vxp::runtime.
cmake_minimum_required(VERSION 3.25)
project(vxp_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(vxp 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE vxp::runtime)
