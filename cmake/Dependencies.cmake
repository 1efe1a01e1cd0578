# Every dependency is a Debian bookworm package (scripts/setup installs them) found with find_package.

# OpenVDB ships its Find module (and FindTBB/FindBlosc) in its own cmake folder rather than a config file.
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")

find_package(zstd CONFIG REQUIRED)
find_package(xxhash REQUIRED)            # cmake/Findxxhash.cmake: Debian ships only a pkg-config file
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(OpenVDB REQUIRED)
find_package(OpenMesh CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

find_package(PkgConfig REQUIRED)
pkg_check_modules(EGL REQUIRED IMPORTED_TARGET egl)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

if(VXP_BUILD_TESTS)
  find_package(GTest CONFIG REQUIRED)
endif()
if(VXP_BUILD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()
