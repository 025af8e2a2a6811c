// Requests that cannot be parsed (malformed protobuf, a string field that is not UTF-8):
// gRPC's callback API answers them UNIMPLEMENTED with no message, before any handler runs,
// and protobuf writes a raw "[libprotobuf ERROR ...]" line to stderr for the UTF-8 ones. This
// interceptor turns that answer into INVALID_ARGUMENT saying what was wrong, with one line in
// the request log; quietProtobufLog() keeps protobuf's lines out of the log.
#pragma once

#include <grpcpp/support/server_interceptor.h>

#include <memory>

#include "service/request_log.h"

namespace terralux::service {

// For ServerBuilder::experimental().SetInterceptorCreators; `log` must outlive the server.
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> unparseableRequests(
    RequestLog& log);

// Protobuf's own log lines (once per malformed request) dropped for UTF-8 errors, which the
// interceptor reports, and otherwise written as one escaped line. Process-wide.
void quietProtobufLog();

}  // namespace terralux::service
