# docker compose -f docker/compose.yaml up --build
services:
  pkbarrier:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: pkbarrier:latest
    command: ["serve"]
    ports:
      - "127.0.0.1:8080:8080"
    environment:
      PKB_HOST: "0.0.0.0"
      PKB_PORT: "8080"
      PKB_QUEUE_CAPACITY: "1024"
      PKB_CACHE_BYTES: "268435456"
      PKB_DEADLINE_S: "300"
      PKB_GRACE_S: "20"
      PKB_LOG_LEVEL: "info"
    stop_grace_period: 30s
    read_only: true
    restart: unless-stopped
