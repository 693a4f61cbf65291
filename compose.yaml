# Run the image locally: `docker compose up --build -d` (or docker-compose 1.29), then
# http://127.0.0.1:8000/docs. Health is the image's HEALTHCHECK on /healthz (`docker compose ps`).
# Hardened as in deploy/k8s: read-only root filesystem, no capabilities, no privilege escalation.
# BASE_IMAGE, IMAGE and HOST_PORT come from the shell if set (tests/container uses them).
services:
  rotation-service:
    build:
      context: .
      args:
        BASE_IMAGE: ${BASE_IMAGE:-python:3.12-slim}
    image: ${IMAGE:-rotation-service:latest}
    ports:
      - "127.0.0.1:${HOST_PORT:-8000}:8000"
    environment:
      ROTATION_LOG_LEVEL: info
      # ROTATION_WORKERS: "1"  # default: the CPUs the container may use
    read_only: true
    tmpfs:
      - /tmp
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    stop_grace_period: 10s
    restart: unless-stopped
