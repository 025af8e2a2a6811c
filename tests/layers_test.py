"""The folders' layers, read from the #include lines: common/ (the bottom layer) includes
only itself and the standard library; nothing under server/ includes a header of client/;
the engine (server/engine/) includes neither gRPC, protobuf nor GDAL. A quoted include is
resolved as the compiler would: beside the file, then in each include folder of the build.
    python3 tests/layers_test.py REPO_ROOT"""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1]).resolve()
include = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')
folders = {  # the include folders a layer's targets see, in order
    "common": ["common"],
    "server": ["server", ".", "common", "proto"],
}
bad = []
counted = 0


def resolve(source, name, dirs):
    for d in [source.parent] + [root / x for x in dirs]:
        if (d / name).is_file():
            return (d / name).resolve()
    return None


for layer, dirs in folders.items():
    for source in sorted((root / layer).rglob("*")):
        if source.suffix not in (".h", ".cpp"):
            continue
        rel = source.relative_to(root)
        for line in source.read_text(errors="replace").splitlines():
            m = include.match(line)
            if not m:
                continue
            counted += 1
            kind, name = m.groups()
            if kind == "<":
                if layer == "common" or rel.parts[:2] == ("server", "engine"):
                    if re.match(r"(grpc|google/protobuf|gdal|cpl_|ogr_)", name):
                        bad.append(f"{rel}: <{name}> below the layers that may use it")
                continue
            found = resolve(source, name, dirs)
            if found is None:
                # Generated protos live in the build tree; any other unresolved name would be
                # found through a folder this layer must not see.
                if name.startswith("terralux/v1/") and name.endswith(".pb.h"):
                    continue
                for other in ("client/lib", "client/render", "client/cli", "server"):
                    if (root / other / name).is_file():
                        bad.append(f"{rel}: \"{name}\" is {other}/{name}, outside {layer}'s layers")
                        break
                else:
                    bad.append(f"{rel}: \"{name}\" not found in {', '.join(dirs)}")
                continue
            top = found.relative_to(root).parts[0]
            if layer == "common" and top != "common":
                bad.append(f"{rel}: \"{name}\" is above the bottom layer")
            if layer == "server" and top == "client":
                bad.append(f"{rel}: \"{name}\" is a client header")

print(f"{counted} include lines read under {', '.join(folders)}")
for b in bad:
    print("FAIL:", b)
sys.exit(1 if bad else 0)
