# pkbarrier image: the same install and build scripts the README uses (tools/install_deps.sh,
# tools/build.sh), Debian bookworm, multi-stage, non-root, health check on /readyz.
# Build from the repository root:  docker build -f docker/Dockerfile -t pkbarrier .
# Run:                             docker run --rm -p 8080:8080 pkbarrier
# The CLI is still there:          docker run --rm -i pkbarrier analyze - < examples/chapter5_dispersal.json
FROM debian:bookworm AS build
WORKDIR /src
COPY . .
RUN bash tools/install_deps.sh && PKB_BUILD_DIR=build bash tools/build.sh -DPKB_BUILD_TESTS=OFF -DPKB_BUILD_BENCH=OFF

FROM debian:bookworm-slim
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libsundials-cvode6 libsundials-nvecserial6 libcpp-httplib0.11 libspdlog1.10 libprometheus-cpp-core1.0 libssl3 curl ca-certificates \
    && rm -rf /var/lib/apt/lists/* && useradd --system --uid 10001 pkbarrier
COPY --from=build /src/build/server/pkbarrier /usr/local/bin/pkbarrier
COPY --from=build /src/examples /usr/share/pkbarrier/examples
USER pkbarrier
# Inside a container the service must listen on all interfaces.
ENV PKB_HOST=0.0.0.0 PKB_PORT=8080
EXPOSE 8080
# /readyz is 503 while draining or when the queue is full.
HEALTHCHECK --interval=10s --timeout=3s --start-period=5s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/readyz >/dev/null || exit 1
# SIGTERM drains (PKB_GRACE_S, default 20 s): keep docker's stop timeout above it.
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/pkbarrier"]
CMD ["serve"]
