#!/usr/bin/env python3
"""Fetch one lit tile from terralux-server: proof that the API serves any language.

Uses only Debian's python3-grpcio and python3-protobuf and the modules generated from
proto/terralux/v1/terralux.proto (the build puts them in build/client/python; add that
folder to PYTHONPATH).

    fetch_lightmap.py --server 127.0.0.1:50051 --terrain demo --sun 135,35 --out tile.ppm

Writes the tile as an 8-bit sRGB PPM and prints a JSON summary on stdout.
"""
import argparse
import json
import sys

import grpc
from terralux.v1 import terralux_pb2, terralux_pb2_grpc


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", required=True, help="HOST:PORT of terralux-server")
    parser.add_argument("--terrain", default="demo")
    parser.add_argument("--sun", default="135,35", help="azimuth,elevation in degrees")
    parser.add_argument("--tile", default="0,0,0", help="level,x,y")
    parser.add_argument("--out", required=True, help="output .ppm")
    args = parser.parse_args()
    azimuth, elevation = (float(v) for v in args.sun.split(","))
    level, x, y = (int(v) for v in args.tile.split(","))

    with grpc.insecure_channel(args.server) as channel:
        stub = terralux_pb2_grpc.TerraluxStub(channel)
        request = terralux_pb2.GetLightmapRequest(
            terrain=args.terrain,
            tile=terralux_pb2.TileId(level=level, x=x, y=y),
            lighting=terralux_pb2.LightingParameters(
                sun=terralux_pb2.SunDirection(azimuth_deg=azimuth, elevation_deg=elevation),
                encoding=terralux_pb2.ENCODING_SRGB8,
            ),
        )
        try:
            tile = stub.GetLightmap(request, timeout=60, wait_for_ready=True)
        except grpc.RpcError as error:
            print(f"fetch_lightmap: error: {error.code().name}: {error.details()}", file=sys.stderr)
            return 1

    expected = tile.width * tile.height * 3
    if len(tile.data) != expected:
        print(f"fetch_lightmap: error: {len(tile.data)} bytes, expected {expected}", file=sys.stderr)
        return 1
    with open(args.out, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (tile.width, tile.height))
        f.write(tile.data)
    print(json.dumps({
        "width": tile.width,
        "height": tile.height,
        "mean": sum(tile.data) / len(tile.data),
        "sun_elevation_deg": tile.sun_elevation_deg,
        "terrain_version": tile.terrain_version,
    }))
    return 0


if __name__ == "__main__":
    sys.exit(main())
