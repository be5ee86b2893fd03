# pkbarrier image: the same install and build scripts the README uses.
# Build from the repository root:  docker build -f docker/Dockerfile -t pkbarrier .
# Until the HTTP service lands (issue 3) the image runs the CLI:
#   docker run --rm -i pkbarrier analyze - < examples/chapter5_dispersal.json
FROM debian:bookworm AS build
WORKDIR /src
COPY . .
RUN bash tools/install_deps.sh && PKB_BUILD_DIR=build bash tools/build.sh -DPKB_BUILD_TESTS=OFF -DPKB_BUILD_BENCH=OFF

FROM debian:bookworm-slim
RUN apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      libsundials-cvode6 libsundials-nvecserial6 libcpp-httplib0.11 libspdlog1.10 \
    && rm -rf /var/lib/apt/lists/* && useradd --system --uid 10001 pkbarrier
COPY --from=build /src/build/server/pkbarrier /usr/local/bin/pkbarrier
COPY --from=build /src/examples /usr/share/pkbarrier/examples
USER pkbarrier
ENTRYPOINT ["/usr/local/bin/pkbarrier"]
CMD ["--version"]
