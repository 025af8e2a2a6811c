#!/usr/bin/env python3
"""Proves that the test suite can fail: builds deliberately broken variants ("mutants") of
terralux and runs ctest on each. Every mutant must turn at least one test red; a mutant that
survives names a property that no test checks.

Slow (one incremental build and one ctest run per mutant), so it is not part of tests/run.sh;
run it after changing tests or the code a mutant touches:

    python3 tests/mutation/run_mutants.py                 # every mutant
    python3 tests/mutation/run_mutants.py point-sun       # the named ones
    python3 tests/mutation/run_mutants.py --list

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


MUTANTS = [
    Mutant("no-curvature", "server/engine/horizon.h",
           "return curvature ? 0.5 / effectiveRadius() : 0.0;", "return 0.0;",
           "earth curvature lowers distant terrain by d^2 / 2R_eff"),
    Mutant("double-curvature", "server/engine/horizon.h",
           "return curvature ? 0.5 / effectiveRadius() : 0.0;",
           "return curvature ? 1.0 / effectiveRadius() : 0.0;",
           "the drop is d^2 / 2R_eff, not d^2 / R_eff"),
    Mutant("no-refraction", "server/engine/horizon.h",
           "return earth_radius / (1.0 - refraction);", "return earth_radius;",
           "refraction enlarges the radius to R / (1 - k)"),
    Mutant("point-sun", "server/engine/sun.cpp",
           "const double x = (sunElevation - horizon) / radius;",
           "const double x = (sunElevation - horizon) / (0 * radius + 1e-6);",
           "the sun is a disc of the requested radius (soft shadows)"),
    Mutant("bands-in-radians", "server/tools/terralux_bake.cpp",
           "p[i] = static_cast<float>(degrees(p[i]));", "p[i] = static_cast<float>(p[i]);",
           "horizon bands are written in degrees", "Bake"),
    Mutant("albedo-dropped", "server/service/request_translation.cpp",
           "p.albedo = {r.albedo(0), r.albedo(0), r.albedo(0)};", "(void)r;",
           "the request's albedo reaches the engine", "Service|RequestMapping"),
    Mutant("constant-bound", "server/engine/interreflection.cpp",
           "  if (mode == InterreflectionMode::kNone) return 0;\n",
           "  if (mode == InterreflectionMode::kNone) return 0;\n  if (g.width > 0) return 1.0;\n",
           "the interreflection bound is measured, not a constant", "Lightmap|Adaptive"),
    Mutant("srgb-gamma-2.2", "client/render/tone_map.h",
           "return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;",
           "return std::pow(v, 1 / 2.2f);",
           "8-bit output is IEC 61966-2-1 sRGB", "Render"),
    Mutant("stale-cache-key", "server/service/disk_cache.cpp",
           "h = hashBytes(&context, sizeof context, h);", "(void)context;",
           "a windowed tile's cache key names what its far field reads", "Hardening|Disk|Windowed"),
    # The path tracer, the lightmap's truth, must itself be checked (tests/reference).
    Mutant("tracer-disc-by-angle", "tests/reference/path_tracer.cpp",
           "const double cosT = 1 - a * (1 - cosRadius_), sinT",
           "const double cosT = std::cos(a * std::acos(cosRadius_)), sinT",
           "the traced sun's disc is sampled uniformly over its solid angle", "PathTracer"),
    Mutant("tracer-ground-as-sky", "tests/reference/path_tracer.cpp",
           "    if (d.z > 0) {\n      if (!lighting_.sky)", "    if (true) {\n      if (!lighting_.sky)",
           "the traced sky ends at the horizontal", "PathTracer"),
    Mutant("tracer-loses-bounces", "tests/reference/path_tracer.cpp",
           "gather(y, hit.normal, bounces - 1, rng);", "gather(y, hit.normal, bounces - 20, rng);",
           "every traced path is followed to its last bounce (white furnace)", "PathTracer"),
    # The default relight's bounce: the one-pass form (addInterreflection's runs only with a
    # tolerance, and tripling it there leaves lightmap_target green).
    Mutant("triple-neighbourhood-bounce", "server/engine/neighbourhood_pass.cpp",
           "static_cast<double>(albedo[c]) * (s * k) * seen",
           "static_cast<double>(albedo[c]) * 3 * (s * k) * seen",
           "the default lightmap is within 2 % of the path tracer", "lightmap_target"),
    Mutant("triple-bounce-with-tolerance", "server/engine/interreflection.cpp",
           "(sum[j][ch] / count) * seen);", "(sum[j][ch] / count) * 3 * seen);",
           "with a tolerance that keeps it, the bounce is the one-pass form's", "Lightmap"),
    Mutant("sun-horizon-ignored", "server/engine/direct_light.cpp",
           "if (!p.sun_horizon.empty()) {", "if (false) {",
           "the relight reads the sun's own horizon where it is given", "SunHorizon|lightmap_target"),
    Mutant("edge-line-dropped", "server/engine/sweep_lines.h",
           "const bool outsideEdge = t > 0 && (row == -1 || row == nb - 1);",
           "const bool outsideEdge = false;",
           "an edge row's texels blend two lines as the interior's do", "HorizonAccuracy"),
    Mutant("short-near-march", "server/engine/sweep_near_field.h",
           "return std::fabs(m) == 1 ? kSweepPeakSteps : kSweepNearSteps;",
           "return kSweepPeakSteps;",
           "the sweep's horizon tail meets p95 <= 0.1, p99 <= 0.25 degrees on the steep DEMs",
           "horizon_tail_target"),
    Mutant("lines-past-the-exit", "server/engine/sweep_near_field.cpp",
           "best[a] = inside < static_cast<int>(st.taps.size()) ? nearest : std::max(best[a], nearest);",
           "best[a] = std::max(best[a], nearest);",
           "a ray that leaves the grid within the march takes no far field from its lines",
           "HorizonAccuracy"),
    Mutant("no-march-to-the-edge", "server/engine/horizon_sweep.cpp",
           "if (!limited && nearSteps == kNearSteps) {", "if (false) {",
           "rows whose rays leave the grid sideways march to the edge, taking no lines",
           "HorizonAccuracy"),
    Mutant("tops-read-one-tap", "server/engine/sweep_near_field.cpp",
           "const float* z2 = tapZ[s.to];", "const float* z2 = tapZ[s.from];",
           "a cell's parabola top runs through both of its kinks", "BilinearHorizon"),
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
    args = ap.parse_args()
    if args.list:
        for m in MUTANTS:
            print(f"{m.name:20} {m.path}: {m.why}")
        return 0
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
                run(["cmake", "--build", "build", "-j", jobs], tree, log)
                ctest = ["ctest", "--test-dir", build, "-j", jobs, "--timeout", "300", "-E", "^fuzz"]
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
        print(f"| {m.name} | {m.why} | {', '.join(red) if red else '**none**'} |")
    print(f"\nlog: {logpath}")
    if not args.keep:
        run(["git", "worktree", "remove", "--force", tree], repo)
    if survivors:
        print(f"survivors: {', '.join(survivors)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
