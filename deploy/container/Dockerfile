# One image for every coplan process; the entrypoint runs the one a container is for.
#   docker build -f deploy/container/Dockerfile -t coplan .        (from the repository root)
#   docker run --rm coplan agent --id 0 --config /etc/coplan/default.json
# deploy/container/check.sh builds it and runs the compose mission (podman, as root).
#
# Stages:
#   deps          the build's Debian packages: its own layer, so a code change reinstalls nothing
#   build         the programs only (no tests, no benchmarks), installed into /opt/coplan
#   runtime-base  only what the programs load (install-deps.sh --runtime; no apt cache), the user,
#                 /out
#   prebuilt      runtime-base + programs built on the host (`--target prebuilt`, context made by
#                 check.sh --prebuilt: prebuilt/ holds bin/ and scenarios/); CI's fast path
#   runtime       runtime-base + the programs of the build stage (the default target)

FROM debian:12 AS deps
COPY deploy/install-deps.sh /src/deploy/install-deps.sh
RUN /src/deploy/install-deps.sh --build && apt-get clean && rm -rf /var/lib/apt/lists/*

FROM deps AS build
COPY . /src
WORKDIR /src
RUN rm -rf build \
 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCOPLAN_BUILD_TESTS=OFF -DCOPLAN_BUILD_BENCHMARKS=OFF \
 && cmake --build build -j"$(nproc)" \
 && deploy/container/stage.sh build /opt/coplan

FROM debian:12 AS runtime-base
LABEL org.coplan.image=runtime
COPY deploy/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh --runtime && apt-get clean && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh \
 && useradd --uid 10001 --create-home --home-dir /home/coplan coplan \
 && install -d -o coplan -g coplan /out
ENV PATH=/opt/coplan/bin:$PATH \
    COPLAN_CONFIG=/opt/coplan/scenarios/default.json \
    COPLAN_HEALTH_FILE=/tmp/coplan.health
USER coplan
WORKDIR /home/coplan
ENTRYPOINT ["/opt/coplan/bin/entrypoint.sh"]
CMD ["--help"]

FROM runtime-base AS prebuilt
COPY prebuilt/ /opt/coplan/

FROM runtime-base AS runtime
COPY --from=build /opt/coplan /opt/coplan
