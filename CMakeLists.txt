cmake_minimum_required(VERSION 3.25)
project(edgep4 VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EDGEP4_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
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
endif()

find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
# The eBPF target (lib/deploy/ebpf_object.cpp) loads, fills and attaches with libbpf (libbpf-dev).
pkg_check_modules(LIBBPF REQUIRED IMPORTED_TARGET libbpf)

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
