# tolgrasp: the one CLI binary (local plan/explain/render, cluster client, bench, cluster).
# Every .cc here is part of it; commands register themselves through client/commands.h.
# bench simulate links the coordinator's library: it drives the real Scheduler.
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
file(GLOB client_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(tolgrasp ${client_sources})
target_link_libraries(tolgrasp PRIVATE tolgrasp_coordinator_lib tolgrasp_analysis tolgrasp_proto tolgrasp_dxf tolgrasp_import tolgrasp_sim tolgrasp_core CLI11::CLI11 PkgConfig::CAIRO
  gRPC::grpc++)
tolgrasp_warnings(tolgrasp)
