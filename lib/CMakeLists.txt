# The library, one folder (and one static library) per pipeline stage. A stage may use only
# the stages listed in its target_link_libraries, and only their include directories are on
# its include path, so an #include against the direction below fails the build.
#
#   base      errors, bytes, JSON/CSV input, output layer, processes, hashing, plotting
#   wire      EdgeP4's frame layout and everything that reads or writes frames     -> base
#   table     FSR geometry and the pose-correction table (Algorithm 1)              -> wire base
#   model     tasks files and the bit-exact data-plane model, simulate              -> table wire base
#   synth     realistic operator and gripper traces                                 -> table wire base
#   calibrate thresholds and fixed-point scales from recordings                     -> model table wire base
#   render    P4_16 / MicroC / control-plane files from a tasks file                -> model table wire base
#   deploy    build, load, verify and change a running switch (deploy, task)        -> render model wire base
#   analyze   telemetry captures to latency and traffic reports                     -> model wire base
#   evaluate  sweeps of synthetic inputs through the model (evaluate pose)         -> synth model table wire base
#   twin      the closed loop of both switches, links and hosts (twin)              -> analyze synth model table wire base
#   p4runtime P4Runtime client (generated stubs), entities, deploy/task over it    -> deploy base (only with gRPC)
#
# docs/architecture.md draws the same map.
function(edgep4_stage name)
  cmake_parse_arguments(STAGE "" "" "USES;PRIVATE_USES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(edgep4_${name} STATIC ${sources})
  # A stage is one unit (with EDGEP4_UNITY_BUILD): its files share their headers' parse, and
  # with Ninja the stages still compile side by side. So no two files of a stage may define
  # the same name, even in an anonymous namespace: shared helpers live in a header of the stage.
  set_target_properties(edgep4_${name} PROPERTIES UNITY_BUILD_BATCH_SIZE 0)
  target_include_directories(edgep4_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(edgep4_${name} PUBLIC ${STAGE_USES} PRIVATE ${STAGE_PRIVATE_USES})
endfunction()

add_subdirectory(base)
add_subdirectory(wire)
add_subdirectory(table)
add_subdirectory(model)
add_subdirectory(synth)
add_subdirectory(calibrate)
add_subdirectory(render)
add_subdirectory(deploy)
add_subdirectory(analyze)
add_subdirectory(evaluate)
add_subdirectory(twin)
if(EDGEP4_HAVE_P4RUNTIME)
  add_subdirectory(p4runtime)
endif()

# Everything, for the CLI, the tests and the benchmarks.
add_library(edgep4lib INTERFACE)
target_link_libraries(edgep4lib INTERFACE
  edgep4_base edgep4_wire edgep4_table edgep4_model edgep4_synth edgep4_calibrate
  edgep4_render edgep4_deploy edgep4_analyze edgep4_evaluate edgep4_twin)
