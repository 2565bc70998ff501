# One image for every coplan process; the entrypoint runs the one a container is for.
#   docker build -f deploy/container/Dockerfile -t coplan .        (from the repository root)
#   docker run --rm coplan agent --id 0 --config /etc/coplan/default.json
# Stage 1 builds with the project's own install script; stage 2 carries the programs, the
# scenarios and only the runtime libraries, and runs as an unprivileged user.

FROM debian:12 AS build
COPY deploy/install-deps.sh /src/deploy/install-deps.sh
RUN /src/deploy/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
WORKDIR /src
RUN rm -rf build \
 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCOPLAN_BUILD_TESTS=OFF -DCOPLAN_BUILD_BENCHMARKS=OFF \
 && cmake --build build -j"$(nproc)" \
 && install -d /opt/coplan/bin /opt/coplan/scenarios \
 && cp build/bin/coplan-* /opt/coplan/bin/ \
 && rm -f /opt/coplan/bin/coplan-micro-bench \
 && cp deploy/scenarios/*.json /opt/coplan/scenarios/

FROM debian:12 AS runtime
COPY deploy/install-deps.sh /tmp/install-deps.sh
RUN /tmp/install-deps.sh --runtime && rm -rf /var/lib/apt/lists/* /tmp/install-deps.sh \
 && useradd --system --uid 10001 --create-home --home-dir /home/coplan coplan \
 && install -d -o coplan -g coplan /out
COPY --from=build /opt/coplan /opt/coplan
COPY deploy/container/entrypoint.sh /opt/coplan/bin/entrypoint.sh
ENV PATH=/opt/coplan/bin:$PATH \
    COPLAN_CONFIG=/opt/coplan/scenarios/default.json
USER coplan
WORKDIR /home/coplan
VOLUME ["/out"]
ENTRYPOINT ["/opt/coplan/bin/entrypoint.sh"]
CMD ["--help"]
