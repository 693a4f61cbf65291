# The reverse proxy in front of the rotation service (compose.yaml): Debian's nginx package, run
# as www-data (uid 33) with the configuration beside this file.
#
# BASE_IMAGE is any Debian bookworm image (debian:bookworm-slim by default; the service's own base
# image works too). Where no registry is reachable, ../shared/container/standin-base-image.sh
# builds a local stand-in. nginx is pinned to bookworm's 1.22.1 (with its security updates).
ARG BASE_IMAGE=debian:bookworm-slim
FROM ${BASE_IMAGE}
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends 'nginx=1.22.1-*' \
 && rm -rf /var/lib/apt/lists/* /etc/nginx/sites-enabled /etc/nginx/conf.d \
 && install -d -o www-data -g www-data /var/cache/rotation-proxy
COPY nginx.conf /etc/nginx/nginx.conf
USER 33:33
EXPOSE 8080
# Healthy when it answers through a replica: /healthz, read with bash (the image has no curl).
HEALTHCHECK --interval=5s --timeout=3s --start-period=5s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\n\\r\\n' >&3 && head -c 12 <&3 | grep -q ' 200'"]
ENTRYPOINT ["nginx", "-g", "daemon off;"]
