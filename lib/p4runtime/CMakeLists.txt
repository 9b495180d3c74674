# p4runtime: a P4Runtime client over gRPC (primary arbitration, pipeline config, batched writes
# with per-update errors, reads) and the entities of a rendered runtime.json named by P4Info
# ids, and deploy/task over P4Runtime (the BMv2 target's transactional control channel). The
# stubs are generated from EDGEP4_P4RUNTIME_PROTO_DIR at build time. Uses deploy, base.
set(proto_dir "${EDGEP4_P4RUNTIME_PROTO_DIR}")
set(gen_dir "${CMAKE_CURRENT_BINARY_DIR}/gen")
set(protos p4/v1/p4runtime.proto p4/v1/p4data.proto p4/config/v1/p4info.proto p4/config/v1/p4types.proto
           google/rpc/status.proto google/rpc/code.proto)
set(generated "")
set(inputs "")
foreach(proto ${protos})
  string(REGEX REPLACE "\\.proto$" "" stem "${proto}")
  list(APPEND generated "${gen_dir}/${stem}.pb.cc" "${gen_dir}/${stem}.pb.h")
  list(APPEND inputs "${proto_dir}/${proto}")
endforeach()
list(APPEND generated "${gen_dir}/p4/v1/p4runtime.grpc.pb.cc" "${gen_dir}/p4/v1/p4runtime.grpc.pb.h")
file(MAKE_DIRECTORY "${gen_dir}")
add_custom_command(
  OUTPUT ${generated}
  COMMAND ${EDGEP4_PROTOC} -I "${proto_dir}" --cpp_out "${gen_dir}" ${protos}
  COMMAND ${EDGEP4_PROTOC} -I "${proto_dir}" --grpc_out "${gen_dir}"
          "--plugin=protoc-gen-grpc=${EDGEP4_GRPC_CPP_PLUGIN}" p4/v1/p4runtime.proto
  DEPENDS ${inputs} ${EDGEP4_PROTOC} ${EDGEP4_GRPC_CPP_PLUGIN}
  COMMENT "Generating the P4Runtime stubs from ${proto_dir}"
  VERBATIM)
list(FILTER generated INCLUDE REGEX "\\.cc$")
add_library(edgep4_p4runtime_proto STATIC ${generated})
# Generated code: its headers are system headers to us, and its own warnings are protoc's.
target_include_directories(edgep4_p4runtime_proto SYSTEM PUBLIC "${gen_dir}")
target_compile_options(edgep4_p4runtime_proto PRIVATE -w)
# Generated files define the same file-local names: they cannot share a translation unit.
set_target_properties(edgep4_p4runtime_proto PROPERTIES UNITY_BUILD OFF)
target_link_libraries(edgep4_p4runtime_proto PUBLIC PkgConfig::GRPCPP PkgConfig::PROTOBUF)

edgep4_stage(p4runtime USES edgep4_p4runtime_proto edgep4_deploy edgep4_base)
