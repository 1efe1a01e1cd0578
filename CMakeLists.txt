cmake_minimum_required(VERSION 3.25)
project(vxp VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Screen Space Billboard Voxel Buffer toolchain and runtime")

# Release unless told otherwise: the pipeline stages are slow without optimization.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(VXP_BUILD_TESTS "Build the test suite" ON)
option(VXP_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(VXP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# ThreadSanitizer for the parallel stages (scripts/test --tsan): TBB_DIR must point at a TSan-built oneTBB
# (scripts/tbb-tsan), or TSan reports the synchronisation inside Debian's uninstrumented libtbb as races.
option(VXP_TSAN "Build with ThreadSanitizer" OFF)
# libFuzzer targets (tests/fuzz; clang only, its own build folder: scripts/fuzz uses build-fuzz/).
option(VXP_FUZZ "Build the libFuzzer targets with ASan and UBSan (clang)" OFF)

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)
include(cmake/EmbedShaders.cmake)

# Warnings apply to our targets only; dependency headers are included as SYSTEM by their imported targets.
add_library(vxp_warnings INTERFACE)
target_compile_options(vxp_warnings INTERFACE -Wall -Wextra)
if(VXP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Clang's UBSan also checks the alignment of downcasts, which a oneTBB header fails by design (see the ignorelist).
if((VXP_SANITIZE OR VXP_FUZZ) AND CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  add_compile_options(-fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/tests/ubsan-ignorelist.txt)
endif()
if(VXP_TSAN)
  if(VXP_SANITIZE OR VXP_FUZZ)
    message(FATAL_ERROR "VXP_TSAN cannot be combined with VXP_SANITIZE or VXP_FUZZ (one sanitizer runtime per build)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(VXP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "VXP_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)")
  endif()
  # Coverage instrumentation everywhere; only the fuzz targets link libFuzzer's main (tests/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(formats)
add_subdirectory(runtime)
add_subdirectory(tools)

if(VXP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VXP_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# An engine finds us with find_package(vxp) and links vxp::runtime (which brings vxp::formats).
include(CMakePackageConfigHelpers)
install(EXPORT vxpTargets NAMESPACE vxp:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vxp)
configure_package_config_file(cmake/vxpConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/vxpConfig.cmake"
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vxp)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/vxpConfigVersion.cmake"
                                 COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/vxpConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/vxpConfigVersion.cmake"
        cmake/Findxxhash.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vxp)
