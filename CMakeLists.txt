cmake_minimum_required(VERSION 3.25)
project(edgep4 VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EDGEP4_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# One translation unit per stage library (and a few for the tests): each file alone parses
# nlohmann/json, fmt and gtest again, which was most of an 8-minute build on two cores. OFF
# for a developer's incremental builds, where one changed file then recompiles alone.
option(EDGEP4_UNITY_BUILD "Compile each library's sources as one unit (faster full builds)" ON)
if(EDGEP4_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
  set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)  # the tests: eight files a unit, so both cores have work
endif()
option(EDGEP4_TESTS "Build the test suite" ON)
option(EDGEP4_BENCH "Build the benchmarks" ON)

# libFuzzer targets in fuzz/ need clang; OFF (and refused) with any other compiler.
option(EDGEP4_FUZZ "Build the libFuzzer targets in fuzz/ (clang only; instruments the whole build)" OFF)
if(EDGEP4_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "EDGEP4_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(EDGEP4_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(EDGEP4_SANITIZE)
  # Sanitizer runs exist to catch UB in the per-packet code, so make every finding fatal.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Line tables only (after the build type's -g, so this level wins): a finding still names
  # file and line, and CI's sanitizer build, the longest step of the run, spends far less
  # time writing and linking full debug information for the JSON and fmt templates.
  add_compile_options(-g1)
  # -O1 (after the build type's -O0): the sanitizer suite runs the binary thousands of
  # times, and ASan's own checks stay; findings still name file and line.
  add_compile_options(-O1)
  # At -O1 with ASan, GCC 12 reports std::function members inside std::regex as maybe
  # uninitialised (a known false positive of that combination); the Release build keeps the
  # warning.
  add_compile_options(-Wno-maybe-uninitialized)
endif()

find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
# The eBPF target (lib/deploy/ebpf_object.cpp) loads, fills and attaches with libbpf (libbpf-dev).
pkg_check_modules(LIBBPF REQUIRED IMPORTED_TARGET libbpf)

# P4Runtime (lib/p4runtime): a client generated from the P4Runtime protos at build time. It is
# built where protobuf, gRPC (grpc_cpp_plugin) and the protos are found, and left out with a
# message elsewhere: everything else builds and passes without it.
option(EDGEP4_P4RUNTIME "Build the P4Runtime client where protobuf, gRPC and the protos are found" ON)
set(EDGEP4_P4RUNTIME_PROTO_DIR "${PROJECT_SOURCE_DIR}/../shared/p4tools/proto" CACHE PATH
    "Directory holding p4/v1/p4runtime.proto, p4/config/v1/p4info.proto and google/rpc/status.proto")
set(EDGEP4_HAVE_P4RUNTIME OFF)
if(EDGEP4_P4RUNTIME)
  pkg_check_modules(GRPCPP IMPORTED_TARGET grpc++)
  pkg_check_modules(PROTOBUF IMPORTED_TARGET protobuf)
  find_program(EDGEP4_PROTOC protoc)
  find_program(EDGEP4_GRPC_CPP_PLUGIN grpc_cpp_plugin)
  set(missing "")
  if(NOT GRPCPP_FOUND OR NOT PROTOBUF_FOUND)
    string(APPEND missing " libgrpc++-dev/libprotobuf-dev")
  endif()
  if(NOT EDGEP4_PROTOC OR NOT EDGEP4_GRPC_CPP_PLUGIN)
    string(APPEND missing " protoc/grpc_cpp_plugin (protobuf-compiler, protobuf-compiler-grpc)")
  endif()
  foreach(proto p4/v1/p4runtime.proto p4/v1/p4data.proto p4/config/v1/p4info.proto p4/config/v1/p4types.proto
                google/rpc/status.proto google/rpc/code.proto)
    if(NOT EXISTS "${EDGEP4_P4RUNTIME_PROTO_DIR}/${proto}")
      string(APPEND missing " ${proto} (EDGEP4_P4RUNTIME_PROTO_DIR=${EDGEP4_P4RUNTIME_PROTO_DIR})")
    endif()
  endforeach()
  # Generated code only compiles against the libprotobuf of the protoc that wrote it.
  if(EDGEP4_PROTOC AND PROTOBUF_FOUND)
    execute_process(COMMAND ${EDGEP4_PROTOC} --version OUTPUT_VARIABLE protoc_version OUTPUT_STRIP_TRAILING_WHITESPACE)
    string(REGEX REPLACE "^libprotoc " "" protoc_version "${protoc_version}")
    if(NOT PROTOBUF_VERSION MATCHES "^${protoc_version}")
      string(APPEND missing " a protoc matching libprotobuf (${EDGEP4_PROTOC} is ${protoc_version}, libprotobuf ${PROTOBUF_VERSION})")
    endif()
  endif()
  if(missing STREQUAL "")
    set(EDGEP4_HAVE_P4RUNTIME ON)
    message(STATUS "P4Runtime client: built (protos from ${EDGEP4_P4RUNTIME_PROTO_DIR})")
  else()
    message(STATUS "P4Runtime client: left out, missing${missing}; the P4Runtime tests are not built")
  endif()
endif()

add_subdirectory(lib)
add_subdirectory(cli)
if(EDGEP4_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(EDGEP4_BENCH)
  add_subdirectory(bench)
endif()
if(EDGEP4_FUZZ)
  add_subdirectory(fuzz)
endif()
