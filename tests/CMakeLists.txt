find_package(GTest REQUIRED)
include(GoogleTest)
# Tests mirror lib/: one folder per stage, plus the end-to-end README test at the top.
file(GLOB_RECURSE EDGEP4_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# The P4Runtime client is optional (top-level CMakeLists): its tests come with it.
if(NOT EDGEP4_HAVE_P4RUNTIME)
  list(FILTER EDGEP4_TEST_SOURCES EXCLUDE REGEX "^${CMAKE_CURRENT_SOURCE_DIR}/p4runtime/")
endif()
add_executable(edgep4_tests ${EDGEP4_TEST_SOURCES})
target_link_libraries(edgep4_tests PRIVATE edgep4lib PkgConfig::PCAP GTest::gtest GTest::gtest_main)
if(EDGEP4_HAVE_P4RUNTIME)
  target_link_libraries(edgep4_tests PRIVATE edgep4_p4runtime)
  # Only the README test asks (its P4Runtime block); one file, so the others do not rebuild.
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/readme_test.cpp PROPERTIES COMPILE_DEFINITIONS
                              EDGEP4_HAVE_P4RUNTIME=1)
endif()
# Shared fixtures (test_support.h, deploy_fakes.h, ...) are included by name from any folder.
file(GLOB EDGEP4_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(FILTER EDGEP4_TEST_DIRS EXCLUDE REGEX "/(data|golden)$")
foreach(dir ${EDGEP4_TEST_DIRS})
  if(IS_DIRECTORY ${dir})
    target_include_directories(edgep4_tests PRIVATE ${dir})
  endif()
endforeach()
target_include_directories(edgep4_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# End-to-end tests run the real binary and read the examples shipped in the tree.
target_compile_definitions(edgep4_tests PRIVATE
  EDGEP4_BINARY="$<TARGET_FILE:edgep4>"
  EDGEP4_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(edgep4_tests edgep4)
# Three kinds of test, by what their time is spent on (scripts/test runs every test in the
# Release build, and under the sanitizers all but the "external" ones):
# - EdgeP4's own code: everything not named below.
# - external: a switch or tool EdgeP4 does not build, re-run (p4test and p4c compiling the
#   rendered programs, BMv2 running them, tshark with the dissector, Chromium with the HTML
#   report, the README walkthrough of all of them). The EdgeP4 code they drive is tested under
#   the sanitizers by the tests of its own stage (against fakes where a tool is needed); run
#   under ASan they only took minutes more of the same external work.
# - external and serial: the live BMv2 tests that replay traffic run alone, because
#   simple_switch keeps a 1 kHz stream only while it gets the CPU it needs, and on two cores a
#   second test job beside it starves its receive thread (it then loses runs of input frames
#   and the tremor state leaves the model's).
set(EDGEP4_SERIAL_TESTS "LiveBmv2.*:LiveP4RuntimeDeploy.DeployReplay*")
set(EDGEP4_EXTERNAL_TESTS "Bmv2Conformance.*:Bmv2Integration.*:*CompileGate.*:AnalyzeHtml.*:RenderedLuaDissector.*")
gtest_discover_tests(edgep4_tests TEST_FILTER "-${EDGEP4_SERIAL_TESTS}:${EDGEP4_EXTERNAL_TESTS}:Readme.*"
                     DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
gtest_discover_tests(edgep4_tests TEST_FILTER "${EDGEP4_EXTERNAL_TESTS}" DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS external)
# The README test runs the whole walkthrough (BMv2 and eBPF switches included): about 30 s.
gtest_discover_tests(edgep4_tests TEST_FILTER "Readme.*" DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 1200 LABELS external)
gtest_discover_tests(edgep4_tests TEST_FILTER "${EDGEP4_SERIAL_TESTS}" DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE LABELS external)
