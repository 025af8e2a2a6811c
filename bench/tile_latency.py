#!/usr/bin/env python3
"""Cold and warm GetLightmap latency of terralux-server, per terrain, for the large-terrain bench.

    tile_latency.py --server HOST:PORT --terrain NAME [--terrain NAME ...] [--tiles N]

For each terrain: N distinct level-0 tiles spread over it (cold: their horizons are
computed; the first of them is the server's first tile), then the same tiles again (warm:
relit only), then the middle tile of every coarser level (cold, the first of its level).
Prints one JSON object per terrain with the median and the worst latency in milliseconds,
the server's horizon seconds and each level's first tile.
Needs the modules generated into build/client/python on PYTHONPATH.
"""
import argparse
import json
import statistics
import time

import grpc
from terralux.v1 import terralux_pb2, terralux_pb2_grpc


def fetch(stub, terrain, level, x, y):
    request = terralux_pb2.GetLightmapRequest(
        terrain=terrain,
        tile=terralux_pb2.TileId(level=level, x=x, y=y),
        lighting=terralux_pb2.LightingParameters(
            sun=terralux_pb2.SunDirection(azimuth_deg=135, elevation_deg=25),
            encoding=terralux_pb2.ENCODING_SRGB8))
    t0 = time.perf_counter()
    tile = stub.GetLightmap(request, timeout=600)
    return (time.perf_counter() - t0) * 1000, tile.stats.horizon_seconds


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", required=True)
    parser.add_argument("--terrain", action="append", required=True)
    parser.add_argument("--tiles", type=int, default=12)
    args = parser.parse_args()
    with grpc.insecure_channel(args.server) as channel:
        stub = terralux_pb2_grpc.TerraluxStub(channel)
        grpc.channel_ready_future(channel).result(timeout=600)
        infos = {t.name: t for t in stub.ListTerrains(terralux_pb2.ListTerrainsRequest()).terrains}
        for name in args.terrain:
            info = infos[name]
            # Tiles on a diagonal-ish lattice across the terrain, all distinct.
            n = args.tiles
            tiles = [((i * 7919) % info.tiles_x, (i * info.tiles_y) // n) for i in range(n)]
            cold = [fetch(stub, name, 0, x, y) for x, y in tiles]
            warm = [fetch(stub, name, 0, x, y) for x, y in tiles]
            by_level = [fetch(stub, name, level, t.tiles_x // 2, t.tiles_y // 2)[0]
                        for level, t in enumerate(info.level_tiling) if level > 0]
            print(json.dumps({
                "terrain": name, "size": [info.width, info.height], "tiles": n,
                "first_ms": round(cold[0][0], 1),
                "cold_ms_median": round(statistics.median(c[0] for c in cold), 1),
                "cold_ms_max": round(max(c[0] for c in cold), 1),
                "horizon_s_median": round(statistics.median(c[1] for c in cold), 3),
                "warm_ms_median": round(statistics.median(w[0] for w in warm), 1),
                "first_ms_by_level": [round(cold[0][0])] + [round(ms) for ms in by_level],
            }), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
