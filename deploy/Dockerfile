# terralux-server in a container: built on Debian 12 with the project's one install script,
# run as a non-root user from a slim runtime stage.
#   docker build -f deploy/Dockerfile -t terralux .
#   docker run -p 50051:50051 -v $PWD/terrains:/terrains:ro terralux \
#     --terrain alps=/terrains/N46E008.tif
FROM debian:12 AS build
WORKDIR /src
COPY deploy/install-deps.sh deploy/install-deps.sh
RUN bash deploy/install-deps.sh
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DTERRALUX_BUILD_TESTS=OFF -DTERRALUX_BUILD_BENCH=OFF \
 && cmake --build /build --target terralux-server terralux-bake terralux

FROM debian:12 AS runtime
COPY deploy/install-deps.sh /tmp/install-deps.sh
RUN bash /tmp/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh \
 && useradd --system --uid 10001 --home-dir /nonexistent --shell /usr/sbin/nologin terralux \
 && mkdir -p /cache && chown terralux /cache
COPY --from=build /build/server/terralux-server /build/server/tools/terralux-bake \
     /build/client/cli/terralux /usr/local/bin/
USER 10001
EXPOSE 50051
VOLUME ["/cache"]
ENTRYPOINT ["terralux-server", "--listen", "0.0.0.0:50051", "--cache-dir", "/cache"]
