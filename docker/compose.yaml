# The distributed deployment (README "Scale out"): Debian's Redis with its AOF on a volume,
# two API nodes and N workers, all on one Redis.
#
#   export PKB_TOKENS='read,submit <a token of 16+ characters>'   # the API's bearer tokens
#   export PKB_REDIS_PASSWORD='<a password>'                       # Redis's requirepass
#   docker compose -f docker/compose.yaml up --build --scale worker=3
#
# API node A answers on 127.0.0.1:8080, B on 127.0.0.1:8082; either serves every operation.
# The commands are those the tests run (tests/cli/cluster_serve_test.cc): `pkbarrier serve
# --workers 0 --store …` and `pkbarrier worker --store …`. Redis answers only inside the
# compose network; its password is in the store URL, which the service never logs.
x-store: &store
  PKB_STORE: "redis://:${PKB_REDIS_PASSWORD:?set PKB_REDIS_PASSWORD}@redis:6379"
  PKB_TOKENS: "${PKB_TOKENS:?set PKB_TOKENS to SCOPES TOKEN lines separated by ';'}"
  PKB_LOG_LEVEL: "info"

x-pkbarrier: &pkbarrier
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: pkbarrier:latest
  depends_on:
    redis:
      condition: service_healthy
  read_only: true
  restart: unless-stopped
  stop_grace_period: 30s

services:
  redis:
    build:
      context: ..
      dockerfile: docker/Dockerfile
      target: redis
    image: pkbarrier-redis:latest
    command: ["--appendonly", "yes", "--appendfsync", "everysec", "--dir", "/var/lib/redis",
              "--maxmemory-policy", "noeviction", "--requirepass", "${PKB_REDIS_PASSWORD:?set PKB_REDIS_PASSWORD}"]
    environment:
      REDISCLI_AUTH: "${PKB_REDIS_PASSWORD:?set PKB_REDIS_PASSWORD}"
    volumes:
      - redis-aof:/var/lib/redis
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 3s
      retries: 10
    restart: unless-stopped

  api-a:
    <<: *pkbarrier
    command: ["serve", "--workers", "0"]
    environment:
      <<: *store
      PKB_PORT: "8080"
    ports:
      - "127.0.0.1:8080:8080"

  api-b:
    <<: *pkbarrier
    command: ["serve", "--workers", "0"]
    environment:
      <<: *store
      PKB_PORT: "8080"
    ports:
      - "127.0.0.1:8082:8080"

  # docker compose up --scale worker=N: each replica is one consumer of the stream.
  worker:
    <<: *pkbarrier
    command: ["worker"]
    environment:
      <<: *store
      PKB_PORT: "8081"
      PKB_WORKERS: "0"
      PKB_LEASE_S: "15"

volumes:
  redis-aof:
