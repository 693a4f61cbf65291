# The rotation service as a container. Configuration is only by ROTATION_* environment variables
# (README, "Configuration" and "Deploying"); the image listens on 0.0.0.0:8000 as user 10001.
#
#   docker build -t rotation-service .
#   docker run --rm -p 127.0.0.1:8000:8000 rotation-service
#
# BASE_IMAGE is any Debian-based Python 3.11+ image with `python3 -m venv`; where no registry is
# reachable, ../shared/container/standin-base-image.sh builds a local stand-in.
ARG BASE_IMAGE=python:3.12-slim

FROM ${BASE_IMAGE} AS build
ENV PIP_DISABLE_PIP_VERSION_CHECK=1 PIP_NO_CACHE_DIR=1 PIP_ROOT_USER_ACTION=ignore
WORKDIR /src
RUN python3 -m venv /opt/venv
# Dependencies first, pinned by constraints.txt, so that a change to the code reuses this layer.
COPY pyproject.toml constraints.txt ./
RUN python3 -c 'import tomllib; print(*tomllib.load(open("pyproject.toml", "rb"))["project"]["dependencies"], sep="\n")' > requirements.txt \
 && /opt/venv/bin/pip install -c constraints.txt -r requirements.txt setuptools
COPY README.md ./
COPY service ./service
# The project itself (not editable), then the installers go: nothing runs them in production.
RUN /opt/venv/bin/pip install --no-deps --no-build-isolation . \
 && /opt/venv/bin/pip uninstall --yes setuptools pip

FROM ${BASE_IMAGE}
# One BLAS/OpenMP thread per worker (the entry point sets the same defaults; see service/server.py).
ENV PATH=/opt/venv/bin:$PATH \
    PYTHONUNBUFFERED=1 \
    PYTHONDONTWRITEBYTECODE=1 \
    OPENBLAS_NUM_THREADS=1 \
    OMP_NUM_THREADS=1 \
    MKL_NUM_THREADS=1 \
    ROTATION_HOST=0.0.0.0 \
    ROTATION_PORT=8000
RUN groupadd --gid 10001 rotation \
 && useradd --uid 10001 --gid 10001 --no-create-home --home-dir /nonexistent \
      --shell /usr/sbin/nologin rotation
COPY --from=build /opt/venv /opt/venv
# Numeric, so that Kubernetes' runAsNonRoot can check it without looking the name up.
USER 10001:10001
EXPOSE 8000
HEALTHCHECK --interval=5s --timeout=3s --start-period=10s --retries=3 \
  CMD ["python3", "-c", "import os, urllib.request; urllib.request.urlopen('http://127.0.0.1:%s/healthz' % os.environ.get('ROTATION_PORT', '8000'), timeout=2)"]
ENTRYPOINT ["rotation-service"]
