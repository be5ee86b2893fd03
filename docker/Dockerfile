# pkbarrier image: the same install and build scripts the README uses (tools/install_deps.sh,
# tools/build.sh), Debian bookworm, multi-stage, non-root, health check on /readyz.
# Build from the repository root:  docker build -f docker/Dockerfile -t pkbarrier .
# Run:                             docker run --rm -p 8080:8080 -e PKB_TOKENS='read,submit TOKEN' pkbarrier
#                                  (it listens on all interfaces, so it needs tokens: README)
# The CLI is still there:          docker run --rm -i pkbarrier analyze - < examples/chapter5_dispersal.json
# Workers on a Redis store:        docker run … pkbarrier worker --store redis://:PASSWORD@HOST:6379
# The `redis` stage is Debian's redis-server for docker/compose.yaml.
FROM debian:bookworm AS build
WORKDIR /src
COPY . .
RUN bash tools/install_deps.sh && PKB_BUILD_DIR=build bash tools/build.sh -DPKB_BUILD_TESTS=OFF -DPKB_BUILD_BENCH=OFF

FROM debian:bookworm-slim AS redis
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends redis-server \
    && rm -rf /var/lib/apt/lists/*
USER redis
WORKDIR /var/lib/redis
EXPOSE 6379
ENTRYPOINT ["redis-server"]

FROM debian:bookworm-slim
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libsundials-cvode6 libsundials-nvecserial6 libcpp-httplib0.11 libspdlog1.10 libprometheus-cpp-core1.0 libssl3 \
      libsqlite3-0 libhiredis0.14 libnetcdf19 curl ca-certificates \
    && rm -rf /var/lib/apt/lists/* && useradd --system --uid 10001 pkbarrier \
    && install -d -o pkbarrier -g pkbarrier /var/lib/pkbarrier
COPY --from=build /src/build/server/pkbarrier /usr/local/bin/pkbarrier
COPY --from=build /src/examples /usr/share/pkbarrier/examples
USER pkbarrier
# Inside a container the service must listen on all interfaces; the embedded store lives in
# a volume at /var/lib/pkbarrier (with --store redis://… it is not used).
ENV PKB_HOST=0.0.0.0 PKB_PORT=8080 PKB_DATA_DIR=/var/lib/pkbarrier
VOLUME /var/lib/pkbarrier
EXPOSE 8080
# /readyz is 503 while draining, when the queue is full or the store cannot be reached.
# A worker answers it on its own port (PKB_PORT, or 8081).
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS "http://127.0.0.1:${PKB_PORT:-8080}/readyz" >/dev/null || exit 1
# SIGTERM drains (PKB_GRACE_S, default 20 s): keep docker's stop timeout above it.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/pkbarrier"]
CMD ["serve"]
