# The service as users run it on one machine: two replicas behind a reverse proxy (nginx, from
# Debian's packages: deploy/nginx). `docker compose up --build -d` (or docker-compose 1.29), then
# http://127.0.0.1:8000/docs; `docker compose down --volumes` removes it all.
#
# Only the proxy is published, on 127.0.0.1:${HOST_PORT:-8000}. It buffers whole requests and
# answers, bounds header, body and send times and sizes, and retries a failed connection on the
# other replica (README "Running in production"). The replicas are hardened as in deploy/k8s:
# read-only root filesystem, no capabilities, no privilege escalation.
# BASE_IMAGE (the service's base), PROXY_BASE_IMAGE, IMAGE, PROXY_IMAGE and HOST_PORT come from
# the shell if set (tests/container uses them).
x-replica: &replica
  build:
    context: .
    args:
      BASE_IMAGE: ${BASE_IMAGE:-python:3.12-slim}
  image: ${IMAGE:-rotation-service:latest}
  environment:
    ROTATION_LOG_LEVEL: info
    # One worker per replica; the proxy balances requests over the replicas.
    ROTATION_WORKERS: "1"
    # Longer than the proxy's idle upstream timeout (60 s), so the proxy closes idle ones first.
    ROTATION_KEEP_ALIVE_TIMEOUT: "75"
    # The replicas publish no port: only the proxy reaches them, so its headers are trusted.
    ROTATION_FORWARDED_ALLOW_IPS: "*"
  read_only: true
  tmpfs:
    - /tmp
  cap_drop:
    - ALL
  security_opt:
    - no-new-privileges:true
  # SIGTERM, then ROTATION_GRACEFUL_TIMEOUT (8 s) for requests in flight, before SIGKILL
  stop_grace_period: 10s
  restart: unless-stopped

services:
  service-1: *replica
  service-2: *replica
  proxy:
    build:
      context: deploy/nginx
      args:
        BASE_IMAGE: ${PROXY_BASE_IMAGE:-debian:bookworm-slim}
    image: ${PROXY_IMAGE:-rotation-proxy:latest}
    ports:
      - "127.0.0.1:${HOST_PORT:-8000}:8080"
    depends_on:
      service-1:
        condition: service_healthy
      service-2:
        condition: service_healthy
    read_only: true
    tmpfs:
      - /tmp
    volumes:
      # request bodies and answers buffered beyond memory (up to 1 GB each): on disk
      - proxy-buffers:/var/cache/rotation-proxy
    cap_drop:
      - ALL
    security_opt:
      - no-new-privileges:true
    restart: unless-stopped

volumes:
  proxy-buffers:
