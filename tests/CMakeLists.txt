# One test program per *_test.cc file (LevelDB's leveldb_test() habit), found by folder:
#   tests/core/   links tolgrasp_core only (these also run under the sanitizer preset)
#   tests/proto/  links the proto/conversion library
#   tests/analysis/  the studies (bound, compare, sweep, tradeoff) run in-process
#   tests/coordinator/  the coordinator's sharding and SQLite store (links its library)
#   tests/e2e/    real processes and gRPC servers on loopback (need TOLGRASP_BUILD_SERVICES)
#   tests/worker/ the worker's library in-process (its job cache)
#   tests/faults/ the same, for the slow failure-model tests (label `faults`)
#   tests/import/ DXF import: pure geometry, and drawings written by ezdxf at test time
#   tests/deploy/ the deployment scripts deploy/test/*.sh (container, Slurm, k8s, .deb)
# Each gtest case becomes its own ctest entry with a timeout, so no test can hang the suite.

# Debian's interpreter, where python3-ezdxf (scripts/setup) is installed: the DXF fixtures are
# written at test time by tests/import/make_dxf_fixtures.py (not by a python on PATH, which may
# be a virtualenv without Debian's packages).
find_program(TOLGRASP_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TOLGRASP_PYTHON)
  set(TOLGRASP_PYTHON /usr/bin/python3)
endif()

function(tolgrasp_test_folder folder label timeout)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cc)
  foreach(source ${sources})
    get_filename_component(name ${source} NAME_WE)
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE
      TOLGRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      TOLGRASP_BINARY_DIR="${PROJECT_BINARY_DIR}"
      TOLGRASP_PYTHON="${TOLGRASP_PYTHON}")
    tolgrasp_warnings(${name})
    gtest_discover_tests(${name}
      PROPERTIES LABELS ${label} TIMEOUT ${timeout}
      DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

tolgrasp_test_folder(core core 300 tolgrasp_core)
# tests/sim/: MuJoCo calibration of the physics-engine validation (label sim, ~10-30 s).
tolgrasp_test_folder(sim sim 600 tolgrasp_sim tolgrasp_core)
if(TARGET tolgrasp_proto)
  tolgrasp_test_folder(proto proto 300 tolgrasp_proto tolgrasp_core)
  # validate_cli_test (tests/sim) and cli_test run the built CLI binary.
  if(TARGET tolgrasp AND TARGET validate_cli_test)
    add_dependencies(validate_cli_test tolgrasp)
  endif()
  # cli_test runs the built CLI binary.
  if(TARGET tolgrasp AND TARGET cli_test)
    add_dependencies(cli_test tolgrasp)
  endif()
  # model_golden_test runs the built CLI binary too.
  if(TARGET tolgrasp AND TARGET model_golden_test)
    add_dependencies(model_golden_test tolgrasp)
  endif()
endif()
if(TARGET tolgrasp_dxf)
  tolgrasp_test_folder(import import 300 tolgrasp_dxf tolgrasp_import tolgrasp_core)
endif()
if(TOLGRASP_BUILD_SERVICES)
  tolgrasp_test_folder(analysis analysis 300 tolgrasp_analysis tolgrasp_proto tolgrasp_core)
  tolgrasp_test_folder(coordinator coordinator 120 tolgrasp_coordinator_lib)
  # database_file_test starts the real coordinator on prepared --db files.
  add_dependencies(database_file_test tolgrasp tolgrasp-worker tolgrasp-coordinator)
  # tests/worker/: the worker's library in-process (its job cache).
  tolgrasp_test_folder(worker worker 120 tolgrasp_worker_lib)
  tolgrasp_test_folder(e2e e2e 300 tolgrasp_proto tolgrasp_core)
  # tests/faults/: real processes too, each test slower than ~20 s (rolling restarts, a full
  # disk, a coordinator restart under a waiting client); `ctest -LE faults` leaves them out.
  tolgrasp_test_folder(faults faults 600 tolgrasp_proto tolgrasp_core)
  # e2e and faults tests start the real binaries; build them first.
  file(GLOB e2e_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/e2e/*_test.cc
    ${CMAKE_CURRENT_SOURCE_DIR}/faults/*_test.cc)
  foreach(source ${e2e_sources})
    get_filename_component(name ${source} NAME_WE)
    add_dependencies(${name} tolgrasp tolgrasp-worker tolgrasp-coordinator)
  endforeach()
  # scheduler_stop_test runs the coordinator's Scheduler in-process against a real worker.
  target_link_libraries(scheduler_stop_test PRIVATE tolgrasp_coordinator_lib)
  # shard_batch_test serves an in-process worker of an earlier version (EvaluateShard only).
  target_link_libraries(shard_batch_test PRIVATE tolgrasp_worker_lib)
  # security_test hashes its bearer tokens the way the tokens file expects (SHA-256).
  find_package(OpenSSL REQUIRED)
  target_link_libraries(security_test PRIVATE OpenSSL::Crypto)
  # deploy/test/*.sh as ctest tests (labels deploy + container/slurm/k8s/deb).
  add_subdirectory(deploy)
endif()
