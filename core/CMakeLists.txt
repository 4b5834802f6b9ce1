# tolgrasp_core: the pure library (geometry, sampling, candidates, mechanics, quality, rounds).
# No I/O, no gRPC, no protobuf. One concept per .h/.cc pair; every .cc here is part of it.
file(GLOB TOLGRASP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tolgrasp_core STATIC ${TOLGRASP_CORE_SOURCES})
target_include_directories(tolgrasp_core PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(tolgrasp_core SYSTEM PUBLIC ${RANDOM123_INCLUDE_DIR})
target_link_libraries(tolgrasp_core PUBLIC Eigen3::Eigen Threads::Threads)
tolgrasp_warnings(tolgrasp_core)
