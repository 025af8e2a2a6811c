#!/usr/bin/env python3
"""Proves that the test suite can fail: builds deliberately broken variants ("mutants") of
terralux and runs ctest on each. Every mutant must turn at least one test red; a mutant that
survives names a property that no test checks.

Slow (one incremental build and one ctest run per mutant), so it is not part of tests/run.sh;
run it after changing tests or the code a mutant touches:

    python3 tests/mutation/run_mutants.py                 # every mutant
    python3 tests/mutation/run_mutants.py point-sun       # the named ones
    python3 tests/mutation/run_mutants.py --list
    python3 tests/mutation/run_mutants.py --check         # each mutant still applies

Each mutant builds only the targets its tests need and runs only those tests, stopping at the
first red one (--all-red runs them all): the whole set takes about an hour on 2 cores.

It works in a detached git worktree of HEAD (so commit first), with ccache when installed.
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass


@dataclass
class Mutant:
    name: str
    path: str   # file relative to the repository root
    old: str    # text that must occur exactly once in the file
    new: str
    why: str    # the property that must be tested for this mutant to die
    tests: str = ""  # ctest -R regex to run (all tests when empty)
    targets: str = ""  # build targets, space-separated (everything when empty)
    timeout: int = 300  # seconds a test may run (a mutant that hangs one is killed by it)


MUTANTS = [
    Mutant("no-curvature", "server/engine/horizon.h",
           "return curvature ? 0.5 / effectiveRadius() : 0.0;", "return 0.0;",
           "earth curvature lowers distant terrain by d^2 / 2R_eff",
           "^(HorizonScenes|FarField)\\.", "engine_tests"),
    Mutant("double-curvature", "server/engine/horizon.h",
           "return curvature ? 0.5 / effectiveRadius() : 0.0;",
           "return curvature ? 1.0 / effectiveRadius() : 0.0;",
           "the drop is d^2 / 2R_eff, not d^2 / R_eff",
           "^(HorizonScenes|FarField)\\.", "engine_tests"),
    Mutant("no-refraction", "server/engine/horizon.h",
           "return earth_radius / (1.0 - refraction);", "return earth_radius;",
           "refraction enlarges the radius to R / (1 - k)",
           "^(HorizonScenes|FarField)\\.", "engine_tests"),
    Mutant("point-sun", "server/engine/sun.cpp",
           "const double x = (sunElevation - horizon) / radius;",
           "const double x = (sunElevation - horizon) / (0 * radius + 1e-6);",
           "the sun is a disc of the requested radius (soft shadows)",
           "^SunDisc\\.", "engine_tests"),
    Mutant("bands-in-radians", "server/tools/terralux_bake.cpp",
           ": static_cast<float>(degrees(p[i]));", ": static_cast<float>(p[i]);",
           "horizon bands are written in degrees", "Bake", "terralux-bake bake_tests"),
    Mutant("albedo-dropped", "server/service/request_translation.cpp",
           "p.albedo = {r.albedo(0), r.albedo(0), r.albedo(0)};", "(void)r;",
           "the request's albedo reaches the engine", "Service|RequestMapping", "service_tests"),
    Mutant("constant-bound", "server/engine/interreflection.cpp",
           "  if (mode == InterreflectionMode::kNone) return 0;\n",
           "  if (mode == InterreflectionMode::kNone) return 0;\n  if (g.width > 0) return 1.0;\n",
           "the interreflection bound is measured, not a constant", "Lightmap|Adaptive", "engine_tests service_tests adaptive_quality lightmap_accuracy"),
    Mutant("srgb-gamma-2.2", "client/render/tone_map.h",
           "return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;",
           "return std::pow(v, 1 / 2.2f);",
           "8-bit output is IEC 61966-2-1 sRGB", "Render", "render_tests"),
    Mutant("stale-cache-key", "server/service/disk_cache.cpp",
           "h = hashBytes(&context, sizeof context, h);", "(void)context;",
           "a windowed tile's cache key names what its far field reads", "Hardening|Disk|Windowed", "service_tests"),
    # The path tracer, the lightmap's truth, must itself be checked (tests/reference).
    Mutant("tracer-disc-by-angle", "tests/reference/path_tracer.cpp",
           "const double cosT = 1 - a * (1 - cosRadius_), sinT",
           "const double cosT = std::cos(a * std::acos(cosRadius_)), sinT",
           "the traced sun's disc is sampled uniformly over its solid angle", "PathTracer", "path_tracer_tests"),
    Mutant("tracer-ground-as-sky", "tests/reference/path_tracer.cpp",
           "    if (d.z > 0) {\n      if (!lighting_.sky)", "    if (true) {\n      if (!lighting_.sky)",
           "the traced sky ends at the horizontal", "PathTracer", "path_tracer_tests"),
    Mutant("tracer-loses-bounces", "tests/reference/path_tracer.cpp",
           "gather(y, hit.normal, bounces - 1, rng);", "gather(y, hit.normal, bounces - 20, rng);",
           "every traced path is followed to its last bounce (white furnace)", "PathTracer", "path_tracer_tests"),
    # The default relight's bounce: the one-pass form (addInterreflection's runs only with a
    # tolerance, and tripling it there leaves lightmap_target green).
    Mutant("triple-neighbourhood-bounce", "server/engine/neighbourhood_pass.cpp",
           "static_cast<double>(albedo[c]) * (s * k) * seen",
           "static_cast<double>(albedo[c]) * 3 * (s * k) * seen",
           "the default lightmap is within 2 % of the path tracer", "lightmap_target", "lightmap_accuracy"),
    Mutant("triple-bounce-with-tolerance", "server/engine/interreflection.cpp",
           "(sum[j][ch] / count) * seen);", "(sum[j][ch] / count) * 3 * seen);",
           "with a tolerance that keeps it, the bounce is the one-pass form's", "Lightmap", "engine_tests lightmap_accuracy"),
    Mutant("sun-horizon-ignored", "server/engine/direct_light.cpp",
           "if (!p.sun_horizon.empty()) {", "if (false) {",
           "the relight reads the sun's own horizon where it is given", "SunHorizon|lightmap_target", "engine_tests lightmap_accuracy"),
    Mutant("edge-line-dropped", "server/engine/sweep_lines.h",
           "const bool outsideEdge = t > 0 && (row == -1 || row == nb - 1);",
           "const bool outsideEdge = false;",
           "an edge row's texels blend two lines as the interior's do",
           # The scalar walk: what runs without AVX2, which SweepKernels compares bit for bit.
           "HorizonAccuracy|SweepKernels", "engine_tests geo_tests"),
    Mutant("short-near-march", "server/engine/sweep_near_field.h",
           "return std::fabs(m) == 1 ? kSweepPeakSteps : kSweepNearSteps;",
           "return kSweepPeakSteps;",
           "the sweep's horizon tail meets p95 <= 0.1, p99 <= 0.25 degrees on the steep DEMs",
           "horizon_tail_target", "horizon_tail"),
    Mutant("lines-past-the-exit", "server/engine/sweep_near_field.cpp",
           "best[a] = inside < static_cast<int>(st.taps.size()) ? nearest : std::max(best[a], nearest);",
           "best[a] = std::max(best[a], nearest);",
           "a ray that leaves the grid within the march takes no far field from its lines",
           "HorizonAccuracy", "engine_tests"),
    Mutant("no-march-to-the-edge", "server/engine/horizon_sweep.cpp",
           "if (!limited && nearSteps == kNearSteps) {", "if (false) {",
           "rows whose rays leave the grid sideways march to the edge, taking no lines",
           "HorizonAccuracy", "engine_tests"),
    Mutant("tops-read-one-tap", "server/engine/sweep_near_field.cpp",
           "const float* z2 = tapZ[s.to];", "const float* z2 = tapZ[s.from];",
           "a cell's parabola top runs through both of its kinks", "BilinearHorizon", "engine_tests"),
    # The properties docs/testing.md tables (one or more a class): each mutant is a bug a
    # reviewer planted by hand, or one like it, that the whole suite once passed.
    # Security: near misses of the token, the token file's length, another CA's certificate.
    Mutant("token-length-ignored", "server/service/tile_service.cpp",
           "unsigned char diff = given.size() == expected.size() ? 0 : 1;", "unsigned char diff = 0;",
           "a token that is the expected one with a suffix is refused", "^Security\\.", "service_tests"),
    Mutant("short-token-file", "server/main.cpp",
           "if (token.size() < 16) throw", "if (token.size() < 15) throw",
           "--auth-token-file refuses a token of fewer than 16 characters", "^security$",
           "terralux-server terralux"),
    Mutant("client-cert-unverified", "server/main.cpp",
           "? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY",
           "? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_BUT_DONT_VERIFY",
           "with --tls-client-ca, a client certificate of another CA is refused", "^client_tls$",
           "terralux-server terralux"),
    # Cache keys: every input varied alone changes the key.
    Mutant("key-without-azimuth-offset", "server/service/disk_cache.cpp",
           "o.azimuth_offset};", "0.0};",
           "the disk key holds the horizon directions' offset (convergence)", "^CacheKey\\.",
           "service_tests"),
    Mutant("key-dx-for-dy", "server/service/disk_cache.cpp",
           "                             f.dy(),", "                             f.dx(),",
           "the disk key holds both cell sides", "^CacheKey\\.", "service_tests"),
    # Leases: only the holder renews.
    Mutant("anyone-renews", "server/service/redis_leases.cpp",
           "\"if redis.call('get', KEYS[1]) == ARGV[1] then \"\n    \"return redis.call('pexpire', KEYS[1], ARGV[2]) else return 0 end\";",
           "\"return redis.call('pexpire', KEYS[1], ARGV[2])\";",
           "a renewal after expiry fails and never extends the new holder's lease",
           "^RedisLeasesTest\\.", "service_tests"),
    # (Skipping the down state alone survives: the retry time keeps callers off it as well.)
    Mutant("redis-without-timeout", "server/service/redis_leases.cpp",
           "redisSetTimeout(c.get(), limit);", "(void)limit;",
           "a Redis that stopped answering delays one call, then counts as down",
           "^RedisLeasesHung\\.", "service_tests", timeout=60),
    # Inputs users write.
    Mutant("offset-minutes-unsigned", "common/iso8601.cpp",
           "offsetMin = (s[pos] == '-' ? -1 : 1) * (oh * 60 + om);",
           "offsetMin = (s[pos] == '-' ? -1 : 1) * oh * 60 + om;",
           "a negative UTC offset's minutes count west, as its hours do", "^Iso8601\\.", "geo_tests"),
    # Physics parameters, each against an independent value.
    Mutant("refraction-at-15-c", "server/geo/sun_position.cpp",
           "eraRefco(o.pressure_hpa, o.temperature_c, 0.0, 0.55, &refa, &refb);",
           "eraRefco(o.pressure_hpa, 15.0, 0.0, 0.55, &refa, &refb);",
           "the sun's refraction follows the air's temperature (Saemundsson)", "^SunPosition\\.",
           "geo_tests"),
    Mutant("preetham-y-sign", "server/engine/sky.cpp",
           "-0.0641 * t - 0.8989,", "+0.0641 * t - 0.8989,",
           "the clear sky's chromaticity off the zenith is Preetham's", "^ClearSky\\.", "engine_tests"),
    # Both hemispheres and both poles.
    Mutant("south-pole-not-closed", "server/geo/geodesic_rays.cpp",
           "latMin_ = south <= -90 + edge ?", "latMin_ = south <= -90 - edge ?",
           "a geodesic ray goes on past the south pole as past the north", "^GeodesicFarField\\.",
           "geo_tests"),
    Mutant("south-pole-cell-unclamped", "server/geo/raster_source.cpp",
           "std::clamp(g[3] + g[5] * row, -89.999, 89.999)", "std::clamp(g[3] + g[5] * row, -90.0, 89.999)",
           "a cell against the south pole has finite, positive sides", "^RasterSource\\.", "geo_tests"),
    Mutant("south-up-read-as-north-up", "server/geo/raster_source.cpp",
           "  if (georef_.rows_flipped)\n    for (int r = 0; r < h / 2; ++r)",
           "  if (false)\n    for (int r = 0; r < h / 2; ++r)",
           "a south-up raster reads as the north-up ground it describes", "^RasterSource\\.", "geo_tests"),
    Mutant("seam-tiles-stop-at-the-edge", "server/service/tile_geometry.cpp",
           "if (wraps && w + 2 * grow < size)", "if (false && wraps && w + 2 * grow < size)",
           "a windowed tile at the antimeridian sees across it", "^WindowedGlobe\\.", "service_tests"),
    # Voids through every path.
    Mutant("coarse-void-from-the-next-cell", "server/engine/far_field.cpp",
           "f.isVoid(std::min(2 * c, f.width() - 1)", "f.isVoid(std::min(2 * c + 1, f.width() - 1)",
           "every pyramid level is a void exactly where its base cell is", "^Voids\\.", "service_tests"),
    Mutant("void-texels-white-in-png", "server/engine/lightmap.cpp",
           "                           : 0;", "                           : 255;",
           "voids are 0 in 8-bit outputs (NaN in EXR, nodata in GeoTIFF)", "^BakeGeoref\\.",
           "terralux-bake bake_tests"),
    Mutant("gpu-voids-summed", "client/render/gpu_relight_shaders.cpp",
           "    if (d.a >= 0.0) s += vec4(d.rgb, 1.0);", "    s += vec4(d.rgb, 1.0);",
           "the GPU relight's bounce skips void texels as the CPU's does", "^GpuRelight\\.",
           "gpu_relight_tests"),
    # The bake's true azimuths and --time.
    Mutant("azimuth-bands-reversed", "server/engine/true_azimuth.cpp",
           "(gamma.at(c, static_cast<int>(r)) - lo) / spacing", "(hi - gamma.at(c, static_cast<int>(r))) / spacing",
           "each texel takes the horizon runs of its own convergence", "^Bake\\.", "terralux-bake bake_tests"),
    Mutant("time-sun-one-degree-north", "server/tools/bake_inputs.cpp",
           "where.latitude_deg = centre->first;", "where.latitude_deg = centre->first + 1;",
           "--time places the sun over the raster's own centre", "^Bake\\.TimeOnARealDem$",
           "terralux-bake bake_tests"),
    Mutant("cog-without-crs", "server/geo/raster_io.cpp",
           "if (georef.hasCrs()) ds.SetProjection(georef.wkt.c_str());", "(void)ds;",
           "outputs keep the input's CRS", "^Bake\\.Cog", "terralux-bake bake_tests"),
    # The client side.
    Mutant("sky-states-sectors-swapped", "client/render/sky_states.cpp",
           "s.sectors[i] = a.sectors(i) + t * (b.sectors(i) - a.sectors(i));",
           "s.sectors[i] = b.sectors(i) + t * (a.sectors(i) - b.sectors(i));",
           "between two sky-table states the relight is their linear mix", "^SkyStates\\.",
           "render_tests"),
    Mutant("horizon-bytes-of-181-degrees", "server/service/horizon_tile.cpp",
           "std::round((degrees(a) + 90) * 255 / 180)", "std::round((degrees(a) + 90) * 255 / 181)",
           "every StreamHorizonTiles encoding decodes to the unary reply", "^HorizonStream\\.",
           "service_tests"),
    Mutant("horizons-of-another-version", "server/service/horizon_tile.cpp",
           "    if (cached.version != terrain.version()) continue;  // an edit came between\n", "",
           "a reply's horizons and heights are of one version while edits come in",
           "^HorizonStream\\.", "service_tests"),
    # The service's planning and its claims.
    Mutant("flat-by-the-tiles-own-heights", "server/engine/adaptive.cpp",
           "if (terrainMaxHeight <= lo + 1e-3 && hi - lo <= 1e-3) {",
           "if (hi + 0 * terrainMaxHeight <= lo + 1e-3 && hi - lo <= 1e-3) {",
           "a flat tile below higher ground keeps its horizons", "^AdaptiveService\\.", "service_tests"),
    Mutant("replay-one-short", "server/service/change_feed.cpp",
           "while (q.size() > history_) q.pop_front();", "while (q.size() >= history_) q.pop_front();",
           "a watch replays the last 64 changes", "^ChangeFeed\\.", "service_tests"),
    Mutant("queue-unbounded", "server/service/worker_pool.cpp",
           "if (stop_ || (job.bounded && bounded_ >= maxQueue_)) return false;",
           "if (stop_) return false;",
           "a full work queue refuses with RESOURCE_EXHAUSTED", "^Flood\\.", "service_tests"),
    Mutant("flows-drain-in-turn", "server/service/worker_pool.cpp",
           "c.turn.push_back(std::move(flow));", "c.turn.push_front(std::move(flow));",
           "a client's connections take turns; a call waits a round, not the backlog",
           "^(Fairness|WorkerPool)\\.", "service_tests"),
    Mutant("memory-budget-ignores-use", "server/service/memory_budget.cpp",
           "if (bytes > limit_ || used_ > limit_ - bytes) {", "if (bytes > limit_) {",
           "streams of every client share one memory budget", "^MemoryBudget\\.", "service_tests"),
    Mutant("sky-table-count-unchecked", "server/service/sky_table.cpp",
           "if (states * d > kMaxSkySectorTables)", "if (false && states * d > kMaxSkySectorTables)",
           "a sky table of more than 65,536 sector tables is refused before any work",
           "^CallBounds\\.", "service_tests"),
    Mutant("shutdown-without-grace", "server/main.cpp",
           "tiles.beginShutdown(std::chrono::seconds(8));", "tiles.beginShutdown(std::chrono::seconds(0));",
           "on SIGTERM, streams in flight go on for 8 s", "^shutdown$", "terralux-server"),
    Mutant("albedo-of-one-taken", "server/engine/lightmap.cpp",
           "albedo[c] < 1", "albedo[c] <= 1",
           "every lighting field is taken at its documented edges and refused past them",
           "^TileRequest\\.", "service_tests"),
    # Inputs: rasters and command lines.
    Mutant("band-scale-ignored", "server/geo/raster_source.cpp",
           "const bool scaled = scale_ != 1 || offset_ != 0;", "const bool scaled = false;",
           "a band's scale and offset are applied", "^RasterSource\\.", "geo_tests"),
    Mutant("fifo-raster-opened", "server/geo/raster_io.cpp",
           "  if (!std::filesystem::is_regular_file(status) && !std::filesystem::is_directory(status))\n",
           "  if (false)\n",
           "a FIFO given as a raster is left out at once, not opened", "^bad_input$",
           "terralux-server terralux-bake"),
    Mutant("first-of-an-option-twice", "common/options.cpp",
           "    values_[name] = value;", "    values_.emplace(name, value);",
           "an option given twice takes its last value", "^options$",
           "terralux-server terralux-bake terralux terralux-view"),
    # terralux-bake's lighting options and the viewer's tiles.
    Mutant("bake-sky-always-on", "server/tools/bake_inputs.cpp",
           'p.sky = !o.has("no-sky");', "p.sky = true;",
           "terralux-bake's lighting options reach what it writes", "^BakeLighting\\.",
           "terralux-bake bake_tests"),
    Mutant("farthest-tiles-first", "client/render/tile_streamer.cpp",
           "[](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });",
           "[](const Candidate& a, const Candidate& b) { return a.distance > b.distance; });",
           "the viewer's tiles come nearest first", "^TileSelection\\.", "render_tests"),
    Mutant("void-fill-without-smoothing", "server/geo/void_fill.cpp",
           "fill.max_distance, 0, fill.smoothing_iterations,", "fill.max_distance, 0, 0,",
           "voids are filled as gdal_fillnodata.py fills them, smoothing included", "^VoidFill\\.",
           "geo_tests"),
    Mutant("filled-terrain-of-another-version", "server/service/filled_terrains.cpp",
           "if (it != entries_.end() && it->second.version == terrain.version()) {",
           "if (it != entries_.end()) {",
           "a filled terrain follows the terrain's edits", "^VoidFillService\\.", "service_tests"),
    Mutant("view-lightmaps-unfilled", "client/render/tile_streamer.cpp",
           "  *lr.mutable_lighting()->mutable_void_fill() = voidFill_;\n", "",
           "the viewer's lightmaps light voids as the filled ground", "^terralux_view_voids$",
           "terralux-server terralux-view"),
    Mutant("bake-void-mask-inverted", "server/tools/terralux_bake.cpp",
           "w.valid_mask[i] = gVoids[i] ? 0 : 255;", "w.valid_mask[i] = gVoids[i] ? 255 : 0;",
           "terralux-bake's mask band marks exactly the DEM's voids", "^BakeVoidFill\\.",
           "terralux-bake bake_tests"),
]


def run(cmd, cwd, log=None, check=True):
    out = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if log is not None:
        log.write(out.stdout)
    if check and out.returncode != 0:
        sys.exit(f"error: {' '.join(cmd)} failed (rc {out.returncode}):\n{out.stdout[-3000:]}")
    return out


def failed_tests(ctest_output):
    """Names under ctest's 'The following tests FAILED:' list."""
    names, listing = [], False
    for line in ctest_output.splitlines():
        if "The following tests FAILED" in line:
            listing = True
            continue
        m = re.match(r"\s*\d+ - (\S+) \(", line) if listing else None
        if m:
            names.append(m.group(1))
    return names


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="mutants to run (default: all)")
    ap.add_argument("--list", action="store_true", help="list the mutants and exit")
    ap.add_argument("--keep", metavar="DIR", help="worktree folder to use and keep (default: a temporary one)")
    ap.add_argument("--check", action="store_true",
                    help="only check that every mutant's text occurs once in today's code")
    ap.add_argument("--all-red", action="store_true",
                    help="run every chosen test on each mutant (default: stop at the first red one)")
    args = ap.parse_args()
    if args.list:
        for m in MUTANTS:
            print(f"{m.name:34} {m.path}: {m.why}")
        return 0
    if args.check:
        repo = run(["git", "rev-parse", "--show-toplevel"], os.getcwd()).stdout.strip()
        bad = [f"{m.name}: occurs {open(os.path.join(repo, m.path)).read().count(m.old)} times in {m.path}"
               for m in MUTANTS if open(os.path.join(repo, m.path)).read().count(m.old) != 1]
        print("\n".join(bad) if bad else f"all {len(MUTANTS)} mutants apply")
        return 1 if bad else 0
    chosen = [m for m in MUTANTS if not args.names or m.name in args.names]
    unknown = set(args.names) - {m.name for m in MUTANTS}
    if unknown:
        sys.exit(f"error: unknown mutant(s) {', '.join(sorted(unknown))}; --list names them")

    repo = run(["git", "rev-parse", "--show-toplevel"], os.getcwd()).stdout.strip()
    tree = args.keep or tempfile.mkdtemp(prefix="terralux-mutants-")
    if not os.path.exists(os.path.join(tree, ".git")):
        if os.path.isdir(tree):
            os.rmdir(tree)
        run(["git", "worktree", "add", "--detach", tree, "HEAD"], repo)
    else:  # a kept worktree: today's HEAD, its build kept for an incremental one
        head = run(["git", "rev-parse", "HEAD"], repo).stdout.strip()
        # --force: a run stopped while a mutant was applied left it in the tree.
        run(["git", "checkout", "--quiet", "--force", "--detach", head], tree)
    build = os.path.join(tree, "build")
    # With bench/: the accuracy targets on real DEMs (lightmap_target, horizon_tail_target) are
    # ctests there.
    # The shared DEMs beside the repository, not beside the worktree: without them those
    # ctests skip, and a mutant they should catch survives.
    dems = os.path.realpath(os.path.join(repo, "..", "shared", "data", "dem"))
    configure = ["cmake", "-S", ".", "-B", "build", "-G", "Ninja", "-DCMAKE_BUILD_TYPE=RelWithDebInfo",
                 f"-DTERRALUX_DEM_DIR={dems}"]
    if shutil.which("ccache"):
        configure.append("-DCMAKE_CXX_COMPILER_LAUNCHER=ccache")
    logpath = os.path.join(tempfile.gettempdir(), "terralux-mutants.log")
    jobs = str(os.cpu_count() or 2)
    survivors, rows = [], []
    with open(logpath, "w") as log:
        run(configure, tree, log)
        for m in chosen:
            path = os.path.join(tree, m.path)
            text = open(path).read()
            if text.count(m.old) != 1:
                sys.exit(f"error: mutant {m.name}: '{m.old}' occurs {text.count(m.old)} times in {m.path}; "
                         "update the mutant to today's code")
            open(path, "w").write(text.replace(m.old, m.new))
            try:
                print(f"== {m.name}: {m.why}", flush=True)
                targets = ["--target", *m.targets.split()] if m.targets else []
                built = run(["cmake", "--build", "build", "-j", jobs, *targets], tree, log, check=False)
                if built.returncode != 0:  # a mutant must compile (-Werror): fix it, not the code
                    print(f"   does not compile:\n{built.stdout[-1500:]}", flush=True)
                    rows.append((m, None))
                    survivors.append(m.name)
                    continue
                ctest = ["ctest", "--test-dir", build, "-j", jobs, "--timeout", str(m.timeout), "-E", "^fuzz"]
                if not args.all_red:
                    ctest.append("--stop-on-failure")  # one red test kills the mutant
                if m.tests:
                    ctest += ["-R", m.tests]
                out = run(ctest, tree, log, check=False)
            finally:
                open(path, "w").write(text)
            red = failed_tests(out.stdout)
            rows.append((m, red))
            print(f"   {len(red)} red: {', '.join(red) if red else 'NONE (the mutant survives)'}", flush=True)
            if not red:
                survivors.append(m.name)
        run(["cmake", "--build", "build", "-j", jobs], tree, log)  # leave the worktree built and clean

    print("\n| mutant | what it breaks | tests that catch it |\n|---|---|---|")
    for m, red in rows:
        caught = "**does not compile**" if red is None else ", ".join(red) if red else "**none**"
        print(f"| {m.name} | {m.why} | {caught} |")
    print(f"\nlog: {logpath}")
    if not args.keep:
        run(["git", "worktree", "remove", "--force", tree], repo)
    if survivors:
        print(f"survivors: {', '.join(survivors)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
