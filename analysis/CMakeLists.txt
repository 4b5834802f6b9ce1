# tolgrasp_analysis: the paper's studies on top of planning (bound, compare, sweep, tradeoff).
# Each study is a pure function from a base job and a JobRunner (in-process or a coordinator)
# to a result message; the CLI only parses flags and prints. Links proto (the result messages)
# and core; never gRPC: the coordinator runner lives with the client.
file(GLOB analysis_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tolgrasp_analysis STATIC ${analysis_sources})
target_link_libraries(tolgrasp_analysis PUBLIC tolgrasp_proto tolgrasp_core)
target_include_directories(tolgrasp_analysis PUBLIC ${PROJECT_SOURCE_DIR})
tolgrasp_warnings(tolgrasp_analysis)
