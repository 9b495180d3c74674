# Benchmarks are built but never run by the test suite: speed is measured, not asserted.
file(GLOB EDGEP4_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(NOT EDGEP4_HAVE_P4RUNTIME)
  list(FILTER EDGEP4_BENCH_SOURCES EXCLUDE REGEX "/p4runtime_bench\\.cpp$")
endif()
foreach(src ${EDGEP4_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE edgep4lib PkgConfig::PCAP)
endforeach()
# ebpf_bench renders the shipped examples.
target_compile_definitions(ebpf_bench PRIVATE EDGEP4_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# twin_bench runs the example topologies.
target_compile_definitions(twin_bench PRIVATE EDGEP4_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# p4runtime_bench renders examples/tasks-16x16.json and talks P4Runtime.
if(EDGEP4_HAVE_P4RUNTIME)
  target_link_libraries(p4runtime_bench PRIVATE edgep4_p4runtime)
  target_compile_definitions(p4runtime_bench PRIVATE EDGEP4_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
