# Google Benchmark targets (not registered with ctest: they measure, they do not pass or fail).
add_executable(voxelize_benchmark voxelize_benchmark.cpp)
target_link_libraries(voxelize_benchmark PRIVATE vxp_voxelize benchmark::benchmark vxp_warnings)
target_compile_definitions(voxelize_benchmark PRIVATE VXP_SHARED_MODELS="${PROJECT_SOURCE_DIR}/../shared/models")
