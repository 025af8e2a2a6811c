# The gRPC API, generated into a library that the server and the clients link.
find_package(Protobuf REQUIRED)
find_package(gRPC CONFIG REQUIRED)

add_library(terralux_proto terralux/v1/terralux.proto)
# defaults.h (the documented defaults of zero values) sits beside the proto.
target_include_directories(terralux_proto PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:include>)
target_link_libraries(terralux_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
protobuf_generate(TARGET terralux_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET terralux_proto LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
