#!/usr/bin/env python3
"""Checks deploy/: every YAML parses, and the manifests hold together (ctest deploy_manifests).

Kubernetes: each document has apiVersion, kind and metadata.name; the Deployment's selector
matches its pod labels, its containers have an image, a named gRPC port, gRPC readiness and
liveness probes on that port, CPU and memory requests and limits, and run as non-root; every
volume it mounts is declared and every claim it names exists; the Service is headless, selects
the Deployment's pods and targets its port; the HPA scales the Deployment; kustomization lists
every manifest. Redis: the servers' --redis HOST:PORT names a Service that selects a
Redis Deployment's pods on that port; that Deployment passes the same pod checks (non-root,
resources, probes) and persists nothing. Compose: three replicas of the server sharing the
terrain and cache volumes, and a redis service their --redis names.
Dockerfile: multi-stage, installs through deploy/install-deps.sh, runs as a non-root user.
Uses python3-yaml only.
"""
import pathlib
import sys

import yaml

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
errors = []


def need(cond, what):
    if not cond:
        errors.append(what)


k8s = root / "deploy" / "k8s"
docs = {}
for path in sorted(k8s.glob("*.yaml")):
    for doc in yaml.safe_load_all(path.read_text()):
        if doc is None:
            continue
        kind = doc.get("kind")
        need(doc.get("apiVersion") and kind, f"{path.name}: apiVersion and kind")
        if kind != "Kustomization":
            need(doc.get("metadata", {}).get("name"), f"{path.name}: metadata.name")
        docs.setdefault(kind, []).append((path.name, doc))

def images(d):
    return [c.get("image", "") for c in d["spec"]["template"]["spec"]["containers"]]


deployments = docs.get("Deployment", [])
servers_k8s = [(n, d) for n, d in deployments if any(i.startswith("terralux") for i in images(d))]
need(len(servers_k8s) == 1, "one Deployment of terralux-server")
dep_name, dep = servers_k8s[0]
spec = dep["spec"]
labels = spec["template"]["metadata"]["labels"]
need(all(labels.get(k) == v for k, v in spec["selector"]["matchLabels"].items()),
     "Deployment selector matches the pod labels")
need(spec.get("replicas", 0) >= 2, "Deployment runs replicas")
pod = spec["template"]["spec"]
need(pod.get("securityContext", {}).get("runAsNonRoot") is True, "pods run as non-root")
declared = {v["name"]: v for v in pod.get("volumes", [])}
claims = {name for _, d in docs.get("PersistentVolumeClaim", []) for name in [d["metadata"]["name"]]}
for v in declared.values():
    if "persistentVolumeClaim" in v:
        need(v["persistentVolumeClaim"]["claimName"] in claims,
             f"claim {v['persistentVolumeClaim']['claimName']} is defined")
ports = {}
for c in pod["containers"]:
    need(c.get("image"), f"container {c.get('name')}: image")
    for p in c.get("ports", []):
        ports[p.get("name")] = p["containerPort"]
    need("grpc" in ports, "a port named grpc")
    for probe in ("readinessProbe", "livenessProbe"):
        need(c.get(probe, {}).get("grpc", {}).get("port") == ports.get("grpc"),
             f"{probe} uses the gRPC health service on the grpc port")
    res = c.get("resources", {})
    for k in ("requests", "limits"):
        need({"cpu", "memory"} <= set(res.get(k, {})), f"resources.{k} has cpu and memory")
    for m in c.get("volumeMounts", []):
        need(m["name"] in declared, f"volume {m['name']} is declared")

services = docs.get("Service", [])
server_services = [d for _, d in services
                   if all(labels.get(k) == v for k, v in d["spec"]["selector"].items())]
need(len(server_services) == 1, "one Service of the servers")
svc = server_services[0]["spec"]
need(svc.get("clusterIP") == "None", "the Service is headless (clusterIP: None)")
need(all(labels.get(k) == v for k, v in svc["selector"].items()), "Service selects the pods")
need(any(p.get("targetPort") in ("grpc", ports.get("grpc")) for p in svc["ports"]),
     "Service targets the grpc port")



def redis_target(args):
    """HOST, PORT of the --redis in a server's arguments, or None."""
    if "--redis" not in args or args.index("--redis") + 1 >= len(args):
        return None
    host, _, port = args[args.index("--redis") + 1].rpartition(":")
    return host, int(port) if port.isdigit() else None


server_args = [str(a) for c in pod["containers"] for a in c.get("args", [])]
target = redis_target(server_args)
need(target is not None, "the servers share work through Redis (--redis HOST:PORT)")
if target:
    redis_svc = [d for _, d in services if d["metadata"]["name"] == target[0]]
    need(len(redis_svc) == 1, f"a Service named {target[0]} (the servers' --redis)")
    redis_deps = [d for _, d in deployments if any(i.startswith("redis") for i in images(d))]
    need(len(redis_deps) == 1, "one Redis Deployment")
    if redis_svc and redis_deps:
        rs, rd = redis_svc[0]["spec"], redis_deps[0]["spec"]
        rlabels = rd["template"]["metadata"]["labels"]
        need(all(rd["selector"]["matchLabels"].get(k) == v for k, v in rlabels.items()),
             "the Redis Deployment's selector matches its pod labels")
        need(all(rlabels.get(k) == v for k, v in rs["selector"].items()),
             f"Service {target[0]} selects the Redis pods")
        need(not all(labels.get(k) == v for k, v in rs["selector"].items()),
             f"Service {target[0]} does not select the servers")
        need(any(p.get("port") == target[1] for p in rs["ports"]),
             f"Service {target[0]} listens on the servers' --redis port {target[1]}")
        rpod = rd["template"]["spec"]
        need(rpod.get("securityContext", {}).get("runAsNonRoot") is True, "Redis runs as non-root")
        for c in rpod["containers"]:
            res = c.get("resources", {})
            for k in ("requests", "limits"):
                need({"cpu", "memory"} <= set(res.get(k, {})), f"Redis resources.{k} has cpu and memory")
            need("readinessProbe" in c and "livenessProbe" in c, "Redis has readiness and liveness probes")
            args = [str(a) for a in c.get("args", [])]
            need("--save" in args and "--appendonly" in args, "Redis persists nothing (--save '', --appendonly no)")

hpas = docs.get("HorizontalPodAutoscaler", [])
need(len(hpas) == 1, "one HorizontalPodAutoscaler")
ref = hpas[0][1]["spec"]["scaleTargetRef"]
need(ref["kind"] == "Deployment" and ref["name"] == dep["metadata"]["name"], "HPA scales the Deployment")
need(hpas[0][1]["spec"]["minReplicas"] <= hpas[0][1]["spec"]["maxReplicas"], "HPA min <= max")

kust = docs.get("Kustomization", [])
need(len(kust) == 1, "a kustomization")
listed = set(kust[0][1]["resources"])
need(listed == {p.name for p in k8s.glob("*.yaml")} - {"kustomization.yaml"},
     "kustomization lists every manifest")

compose = yaml.safe_load((root / "deploy" / "compose.yaml").read_text())
servers = [s for s in compose["services"].values() if s.get("image", "").startswith("terralux")]
need(len(servers) == 3, "compose runs three server replicas")
for s in servers:
    mounts = {m.split(":")[0] for m in s.get("volumes", [])}
    need({"terrains", "cache"} <= mounts, "each replica mounts terrains and cache")
need({"terrains", "cache"} <= set(compose.get("volumes", {})), "compose declares the volumes")
command = [str(a) for a in compose.get("x-terralux", {}).get("command", [])]
compose_redis = redis_target(command)
need(compose_redis is not None and compose_redis[0] in compose["services"]
     and compose["services"][compose_redis[0]].get("image", "").startswith("redis"),
     "compose's replicas name a redis service in --redis")
for s in servers:
    need(redis_target([str(a) for a in s.get("command", [])]) == compose_redis,
         "every compose replica shares the one Redis")

dockerfile = (root / "deploy" / "Dockerfile").read_text()
need(dockerfile.count("FROM ") >= 2, "Dockerfile is multi-stage")
need("deploy/install-deps.sh" in dockerfile, "Dockerfile installs through deploy/install-deps.sh")
user = [l.split()[1] for l in dockerfile.splitlines() if l.startswith("USER ")]
need(user and user[-1] not in ("root", "0"), "the container runs as a non-root user")

if errors:
    print("deploy: " + "\n deploy: ".join(errors))
    sys.exit(1)
print(f"deploy: {sum(len(v) for v in docs.values())} Kubernetes documents, compose and Dockerfile check out")
