#The bake - lookup stage : the paged lookup table of every level(page directory, pages, coarse occupancy).
add_library(vxp_lookup STATIC lookup_builder.cpp bake_lookup.cpp)
    target_include_directories(vxp_lookup PUBLIC ${PROJECT_SOURCE_DIR})
        target_link_libraries(vxp_lookup PUBLIC vxp_formats vxp_tool_common glm::glm PRIVATE TBB::tbb vxp_warnings)
