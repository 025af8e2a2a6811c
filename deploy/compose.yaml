# Three terralux-server replicas sharing one terrain folder (read-only) and one disk cache
# (horizons computed by one replica are read by the others; a Redis service makes sure each
# cold tile is computed by one replica only). Clients reach them through
# gRPC round robin over the three ports:
#   terralux --server ipv4:127.0.0.1:50051,127.0.0.1:50052,127.0.0.1:50053 info
#   docker compose -f deploy/compose.yaml up --build
x-terralux: &terralux
  build:
    context: ..
    dockerfile: deploy/Dockerfile
  image: terralux:latest
  # The entrypoint adds --cache-dir /cache; --redis: each cold tile computed once by one replica.
  command: ["--terrain", "demo-alps=/terrains/N46E008.tif", "--cache-mb", "1024",
            "--redis", "redis:6379"]
  depends_on: [redis]
  volumes:
    - terrains:/terrains:ro
    - cache:/cache
  restart: unless-stopped
  deploy:
    resources:
      limits:
        cpus: "2"
        memory: 2g

services:
  # Leases and the shared cache's index: coordination only, nothing persisted.
  redis:
    image: redis:7
    command: ["redis-server", "--save", "", "--appendonly", "no"]
    restart: unless-stopped
  terralux-1:
    <<: *terralux
    ports: ["50051:50051"]
  terralux-2:
    <<: *terralux
    ports: ["50052:50051"]
  terralux-3:
    <<: *terralux
    ports: ["50053:50051"]

volumes:
  terrains:
    driver: local
    driver_opts:
      type: none
      o: bind
      device: ../../shared/data/dem
  cache: {}
