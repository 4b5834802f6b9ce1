# tolgrasp-coordinator: accepts jobs, shards them over tolgrasp-worker processes, reduces the
# counts with core's AdaptivePlan and persists jobs, shards and results in SQLite. One concept
# per file: sqlite (RAII over the C API), job_store, sharding, worker_pool, scheduler, service.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)                  # SHA-256 of the bearer tokens (auth.cc)
find_package(prometheus-cpp CONFIG REQUIRED)    # metrics.cc (Debian's prometheus-cpp-dev)

add_library(tolgrasp_coordinator_lib STATIC
  admission.cc
  auth.cc
  clock.cc
  job_store.cc
  metrics.cc
  retention.cc
  scheduler.cc
  service.cc
  shard_counts_codec.cc
  shard_transport.cc
  sim_cluster.cc
  sharding.cc
  sqlite.cc
  watch_hub.cc
  worker_pool.cc)
target_link_libraries(tolgrasp_coordinator_lib PUBLIC tolgrasp_proto tolgrasp_core gRPC::grpc++
  PkgConfig::SQLITE3 OpenSSL::Crypto prometheus-cpp::pull)
target_include_directories(tolgrasp_coordinator_lib PUBLIC ${PROJECT_SOURCE_DIR})
tolgrasp_warnings(tolgrasp_coordinator_lib)

add_executable(tolgrasp-coordinator main.cc)
target_link_libraries(tolgrasp-coordinator PRIVATE tolgrasp_coordinator_lib CLI11::CLI11
  gRPC::grpc++_reflection)
tolgrasp_warnings(tolgrasp-coordinator)
