# Python modules generated from the API with protoc and Debian's grpc_python_plugin.
find_package(Protobuf REQUIRED)
find_program(GRPC_PYTHON_PLUGIN grpc_python_plugin REQUIRED)
set(out ${CMAKE_CURRENT_BINARY_DIR})
add_custom_command(
  OUTPUT ${out}/terralux/v1/terralux_pb2.py ${out}/terralux/v1/terralux_pb2_grpc.py
  COMMAND ${Protobuf_PROTOC_EXECUTABLE} --proto_path=${PROJECT_SOURCE_DIR}/proto --python_out=${out}
          --grpc_python_out=${out} --plugin=protoc-gen-grpc_python=${GRPC_PYTHON_PLUGIN}
          ${PROJECT_SOURCE_DIR}/proto/terralux/v1/terralux.proto
  DEPENDS ${PROJECT_SOURCE_DIR}/proto/terralux/v1/terralux.proto
  COMMENT "Generating the Python client modules")
add_custom_target(terralux_python ALL DEPENDS ${out}/terralux/v1/terralux_pb2_grpc.py)
