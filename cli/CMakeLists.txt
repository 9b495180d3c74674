file(GLOB EDGEP4_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(edgep4 ${EDGEP4_CLI_SOURCES})
target_link_libraries(edgep4 PRIVATE edgep4lib CLI11::CLI11)
# deploy/task --p4runtime exist only where the P4Runtime client was built (top-level CMakeLists).
if(EDGEP4_HAVE_P4RUNTIME)
  target_link_libraries(edgep4 PRIVATE edgep4_p4runtime)
  target_compile_definitions(edgep4 PRIVATE EDGEP4_HAVE_P4RUNTIME=1)
endif()
install(TARGETS edgep4 RUNTIME DESTINATION bin)
# The README and scripts call build/edgep4, so the binary lives at the top of the build tree.
set_target_properties(edgep4 PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The documentation travels with the binary, where its --help says it is.
include(GNUInstallDirs)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
target_compile_definitions(edgep4 PRIVATE EDGEP4_DOC_DIR="${CMAKE_INSTALL_FULL_DOCDIR}")
