#include "service/unparseable_requests.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/stubs/logging.h>
#include <grpcpp/support/interceptor.h>

#include <cstdio>
#include <cstring>
#include <set>
#include <string>

namespace terralux::service {

namespace {

// "/terralux.v1.Terralux/GetTerrain" for every method of the service.
const std::set<std::string>& ourMethods() {
  static const std::set<std::string> names = [] {
    std::set<std::string> out;
    const auto* service =
        google::protobuf::DescriptorPool::generated_pool()->FindServiceByName("terralux.v1.Terralux");
    for (int i = 0; service && i < service->method_count(); ++i)
      out.insert("/" + service->full_name() + "/" + service->method(i)->name());
    return out;
  }();
  return names;
}

class Unparseable final : public grpc::experimental::Interceptor {
 public:
  Unparseable(RequestLog& log, const char* method) : log_(log), method_(method) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    using grpc::experimental::InterceptionHookPoints;
    if (methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      const grpc::Status s = methods->GetSendStatus();
      // Every method of ours is implemented, and the handlers always say why: an empty
      // UNIMPLEMENTED is gRPC's for a request it could not parse. Unknown methods keep it.
      if (s.error_code() == grpc::StatusCode::UNIMPLEMENTED && s.error_message().empty() &&
          ourMethods().count(method_)) {
        const grpc::Status invalid(grpc::StatusCode::INVALID_ARGUMENT,
                                   "the request could not be parsed (malformed protobuf, or a "
                                   "string field that is not UTF-8)");
        methods->ModifySendStatus(invalid);
        const char* slash = std::strrchr(method_, '/');
        log_.write({slash ? slash + 1 : method_, "", 0, invalid, 0, log_.nextId(),
                    "unparseable request"});
      }
    }
    methods->Proceed();
  }

 private:
  RequestLog& log_;
  const char* method_;  // gRPC's, alive as long as the call
};

class Factory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit Factory(RequestLog& log) : log_(log) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override {
    return new Unparseable(log_, info->method());
  }

 private:
  RequestLog& log_;
};

void protobufLine(google::protobuf::LogLevel level, const char* file, int line,
                  const std::string& message) {
  if (message.find("invalid UTF-8") != std::string::npos) return;  // the interceptor's to say
  std::fprintf(stderr, "terralux-server: libprotobuf %s:%d (level %d): %s\n", file, line,
               static_cast<int>(level), jsonEscaped(message, 512).c_str());
}

}  // namespace

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> unparseableRequests(
    RequestLog& log) {
  return std::make_unique<Factory>(log);
}

void quietProtobufLog() { google::protobuf::SetLogHandler(&protobufLine); }

}  // namespace terralux::service
