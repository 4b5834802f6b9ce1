# tolgrasp_proto: the generated messages and services plus the proto <-> core conversion
# (JSON file parsing with field-named errors, validation into core types). Every program
# that speaks the schema links this; core never does.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${gen}/proto)
set(proto_src ${CMAKE_CURRENT_SOURCE_DIR}/tolgrasp.proto)
set(gen_files
  ${gen}/proto/tolgrasp.pb.cc ${gen}/proto/tolgrasp.pb.h
  ${gen}/proto/tolgrasp.grpc.pb.cc ${gen}/proto/tolgrasp.grpc.pb.h)
find_program(GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
add_custom_command(
  OUTPUT ${gen_files}
  COMMAND protobuf::protoc
    --proto_path=${PROJECT_SOURCE_DIR}
    --cpp_out=${gen} --grpc_out=${gen}
    --plugin=protoc-gen-grpc=${GRPC_CPP_PLUGIN}
    ${proto_src}
  DEPENDS ${proto_src}
  COMMENT "protoc: proto/tolgrasp.proto")

add_library(tolgrasp_proto_gen STATIC ${gen_files})
target_include_directories(tolgrasp_proto_gen SYSTEM PUBLIC ${gen})
target_link_libraries(tolgrasp_proto_gen PUBLIC protobuf::libprotobuf gRPC::grpc++)

file(GLOB convert_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(tolgrasp_proto STATIC ${convert_sources})
# OpenSSL: SHA-256 of job specs (job_digest.cc), the name shards give their job.
find_package(OpenSSL REQUIRED)
target_link_libraries(tolgrasp_proto PUBLIC tolgrasp_proto_gen tolgrasp_core gRPC::grpc++_reflection
  OpenSSL::Crypto)
target_include_directories(tolgrasp_proto PUBLIC ${PROJECT_SOURCE_DIR})
tolgrasp_warnings(tolgrasp_proto)
