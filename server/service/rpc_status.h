// What the service's RPC files share: statuses that name the problem, the checks every tile
// request goes through, and refusals. Internal to server/service/.
#pragma once

#include <chrono>
#include <exception>
#include <optional>
#include <string>

#include <grpcpp/grpcpp.h>

#include "geo/void_fill.h"
#include "service/terrain_registry.h"
#include "terralux/v1/terralux.grpc.pb.h"

namespace terralux::service {

using Clock = std::chrono::steady_clock;

// Seconds since t0.
double since(Clock::time_point t0);

grpc::Status invalid(const std::string& msg);
// NOT_FOUND naming the terrain; UNAVAILABLE while it is still loading (come back shortly).
grpc::Status unknownTerrain(const TerrainRegistry& terrains, const std::string& name);

// A tile that could not be made: DATA_LOSS when the terrain's raster cannot be read there (a
// damaged file), INTERNAL otherwise. The client's message names the request; what went wrong
// (paths, library messages) goes to the log only, as `detail`. The server goes on serving.
grpc::Status failedTile(const std::exception& e, std::uint64_t id, std::string& detail);

// RESOURCE_EXHAUSTED when a reply would not fit in one message: said to the client and logged
// as what it is, rather than failing inside gRPC after the handler returned OK.
grpc::Status checkSize(const google::protobuf::Message& reply, std::size_t limit);
// The same before any work, for a reply that will take `bytes` (call_bounds.h).
grpc::Status checkSize(std::size_t bytes, std::size_t limit);

// Looks up the terrain and checks the tile; a non-OK status names the problem.
grpc::Status checkTile(const TerrainRegistry& terrains, const std::string& name,
                       const v1::TileId& tile, const ServedTerrain** out);
// FAILED_PRECONDITION for a void fill on a windowed terrain (filled terrains are held whole).
grpc::Status checkVoidFill(const ServedTerrain& terrain, const std::optional<geo::VoidFill>& fill);
// A request's void fill (`field`) into `fill`: INVALID_ARGUMENT naming the bad member, or
// checkVoidFill's status.
grpc::Status voidFillOf(const ServedTerrain& terrain, const std::string& field,
                        const v1::VoidFill& request, std::optional<geo::VoidFill>& fill);

// The client of a call: its peer address without the port ("ipv4:10.0.0.7", "ipv6:[::1]").
// Limits count per client; the workers take turns per client, then per connection within
// it (context.peer(), with the port).
std::string clientOf(const grpc::ServerContextBase& context);

// A stream refused before it started.
template <class T>
class Refused final : public grpc::ServerWriteReactor<T> {
 public:
  explicit Refused(const grpc::Status& s) { this->Finish(s); }
  void OnDone() override { delete this; }
};

inline const grpc::Status kShuttingDown{grpc::StatusCode::UNAVAILABLE,
                                        "the server is shutting down"};

}  // namespace terralux::service
