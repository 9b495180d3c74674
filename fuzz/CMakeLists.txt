# libFuzzer targets (clang only). The whole build is instrumented for coverage
# (-fsanitize=fuzzer-no-link, set in the top CMakeLists.txt) so the fuzzer sees inside lib/.
file(GLOB EDGEP4_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${EDGEP4_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE edgep4lib)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  if(EDGEP4_TESTS)
    # Regression: replay the seed corpus (no mutation) as part of ctest in fuzz builds.
    # frame_decoder_fuzz's seeds are in corpus/, every other target's in corpus-<target>/.
    if(name STREQUAL "frame_decoder_fuzz")
      set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
    else()
      set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus-${name})
    endif()
    add_test(NAME ${name}_corpus COMMAND ${name} -runs=0 ${corpus})
  endif()
endforeach()
