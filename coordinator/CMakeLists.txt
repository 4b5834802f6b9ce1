# tolgrasp-coordinator: accepts jobs, shards them over tolgrasp-worker processes, reduces the
# counts with core's AdaptivePlan and persists jobs, shards and results in SQLite. One concept
# per file: sqlite (RAII over the C API), job_store, sharding, worker_pool, scheduler, service.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET sqlite3)
find_package(CLI11 CONFIG REQUIRED)

add_library(tolgrasp_coordinator_lib STATIC
  job_store.cc
  scheduler.cc
  service.cc
  sharding.cc
  sqlite.cc
  worker_pool.cc)
target_link_libraries(tolgrasp_coordinator_lib PUBLIC tolgrasp_proto tolgrasp_core gRPC::grpc++
  PkgConfig::SQLITE3)
target_include_directories(tolgrasp_coordinator_lib PUBLIC ${PROJECT_SOURCE_DIR})
tolgrasp_warnings(tolgrasp_coordinator_lib)

add_executable(tolgrasp-coordinator main.cc)
target_link_libraries(tolgrasp-coordinator PRIVATE tolgrasp_coordinator_lib CLI11::CLI11
  gRPC::grpc++_reflection)
tolgrasp_warnings(tolgrasp-coordinator)

# Unit tests of the coordinator's pure parts and its store. They live in tests/coordinator/
# (tests/CMakeLists.txt globs only core/, proto/ and e2e/) and are registered here because they
# link this library; same conventions as tests/CMakeLists.txt (one program per file, label).
file(GLOB coordinator_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/coordinator/*_test.cc)
foreach(source ${coordinator_tests})
  get_filename_component(name ${source} NAME_WE)
  add_executable(coordinator_${name} ${source})
  target_link_libraries(coordinator_${name} PRIVATE tolgrasp_coordinator_lib GTest::gtest
    GTest::gtest_main)
  tolgrasp_warnings(coordinator_${name})
  gtest_discover_tests(coordinator_${name} PROPERTIES LABELS coordinator TIMEOUT 120
    DISCOVERY_TIMEOUT 60)
endforeach()
