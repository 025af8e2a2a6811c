#include "service/rpc_status.h"

#include "geo/raster_source.h"
#include "service/horizon_tile.h"
#include "service/request_log.h"
#include "service/request_translation.h"
#include "service/tile_compute.h"

namespace terralux::service {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

grpc::Status invalid(const std::string& msg) {
  return {grpc::StatusCode::INVALID_ARGUMENT, msg};
}

grpc::Status unknownTerrain(const TerrainRegistry& terrains, const std::string& name) {
  if (terrains.isLoading(name))
    return {grpc::StatusCode::UNAVAILABLE,
            "terrain '" + shownName(name) + "' is still loading; try again shortly"};
  return {grpc::StatusCode::NOT_FOUND, "unknown terrain '" + shownName(name) + "'"};
}

grpc::Status failedTile(const std::exception& e, std::uint64_t id, std::string& detail) {
  detail = e.what();
  const std::string ref = " (request " + std::to_string(id) + "; the server's log has the details)";
  if (dynamic_cast<const geo::RasterError*>(&e))
    return {grpc::StatusCode::DATA_LOSS, "the terrain's raster could not be read here" + ref};
  if (dynamic_cast<const NonFiniteResult*>(&e))
    return {grpc::StatusCode::INTERNAL, std::string(e.what()) + ref};
  if (dynamic_cast<const TerrainChanged*>(&e)) return {grpc::StatusCode::ABORTED, e.what()};
  return {grpc::StatusCode::INTERNAL, "the tile could not be computed" + ref};
}

grpc::Status checkSize(const google::protobuf::Message& reply, std::size_t limit) {
  return checkSize(reply.ByteSizeLong(), limit);
}

grpc::Status checkSize(std::size_t bytes, std::size_t limit) {
  if (bytes <= limit) return grpc::Status::OK;
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          "the reply would be " + std::to_string(bytes) + " bytes, over the message limit of " +
              std::to_string(limit) + "; ask for a smaller tile or half floats"};
}

grpc::Status checkVoidFill(const ServedTerrain& terrain, const std::optional<geo::VoidFill>& fill) {
  if (fill && terrain.windowed())
    return {grpc::StatusCode::FAILED_PRECONDITION,
            "void_fill is served for terrains held in memory; '" + terrain.name() +
                "' is windowed (fill its raster with gdal_fillnodata.py instead)"};
  return grpc::Status::OK;
}

grpc::Status voidFillOf(const ServedTerrain& terrain, const std::string& field,
                        const v1::VoidFill& request, std::optional<geo::VoidFill>& fill) {
  try {
    fill = voidFillFrom(field, request);
  } catch (const InvalidInput& e) {
    return invalid(e.what());
  }
  return checkVoidFill(terrain, fill);
}

grpc::Status checkTile(const TerrainRegistry& terrains, const std::string& name,
                       const v1::TileId& tile, const ServedTerrain** out) {
  *out = terrains.find(name);
  if (!*out) return unknownTerrain(terrains, name);
  const ServedTerrain& t = **out;
  if (tile.level() < 0 || tile.level() >= t.levels())
    return invalid("level " + std::to_string(tile.level()) + " out of range [0, " +
                   std::to_string(t.levels()) + ")");
  if (tile.x() < 0 || tile.x() >= t.tilesX(tile.level()) || tile.y() < 0 ||
      tile.y() >= t.tilesY(tile.level()))
    return invalid("tile (" + std::to_string(tile.x()) + ", " + std::to_string(tile.y()) +
                   ") out of range at level " + std::to_string(tile.level()) + ": " +
                   std::to_string(t.tilesX(tile.level())) + " x " +
                   std::to_string(t.tilesY(tile.level())) + " tiles");
  return grpc::Status::OK;
}

std::string clientOf(const grpc::ServerContextBase& context) {
  const std::string peer = context.peer();
  const auto colon = peer.rfind(':');
  const auto first = peer.find(':');
  return colon != std::string::npos && colon != first ? peer.substr(0, colon) : peer;
}

}  // namespace terralux::service
