# tolgrasp-worker: the stateless gRPC server that evaluates shards with core's EvaluateShard.
# The service lives in a library so the coordinator's throughput benchmark can embed workers.
add_library(tolgrasp_worker_lib STATIC
  cancel_watcher.cc
  job_cache.cc
  worker_service.cc)
target_link_libraries(tolgrasp_worker_lib PUBLIC tolgrasp_proto tolgrasp_core gRPC::grpc++)
target_include_directories(tolgrasp_worker_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(tolgrasp_worker_lib PUBLIC TOLGRASP_VERSION="${PROJECT_VERSION}")
tolgrasp_warnings(tolgrasp_worker_lib)

find_package(CLI11 CONFIG REQUIRED)
add_executable(tolgrasp-worker main.cc)
target_link_libraries(tolgrasp-worker PRIVATE tolgrasp_worker_lib CLI11::CLI11
  gRPC::grpc++_reflection)
tolgrasp_warnings(tolgrasp-worker)
