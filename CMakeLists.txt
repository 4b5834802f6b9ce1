cmake_minimum_required(VERSION 3.25)
project(tolgrasp VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(TOLGRASP_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(TOLGRASP_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(TOLGRASP_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(TOLGRASP_BUILD_SERVICES "Build everything beyond core: proto, CLI, worker, coordinator (OFF: core and its tests only)" ON)

# Warnings for our own targets only (generated protobuf code gets none).
set(TOLGRASP_WARNINGS -Wall -Wextra -Wshadow -Wconversion -Wsign-conversion
    -Wnon-virtual-dtor -Wold-style-cast -Woverloaded-virtual -Wpedantic)
if(TOLGRASP_WERROR)
  list(APPEND TOLGRASP_WARNINGS -Werror)
endif()
if(TOLGRASP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Applies the project's warning flags to a target of ours.
function(tolgrasp_warnings target)
  target_compile_options(${target} PRIVATE ${TOLGRASP_WARNINGS})
endfunction()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

enable_testing()
find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(core)
if(TOLGRASP_BUILD_SERVICES)
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  add_subdirectory(proto)
  add_subdirectory(client)
  add_subdirectory(worker)
  add_subdirectory(coordinator)
endif()
add_subdirectory(tests)
if(TOLGRASP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
