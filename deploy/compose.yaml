# One container per coplan process: the four agents of default.json, its fusion, planner and
# mapper, on one bridge network. From the repository root:
#   docker compose -f deploy/compose.yaml up --build      (every container exits when the mission ends)
# The map, trace, summary and figures land in the volume `coplan-out` (mapper: /out).
# Per-agent settings come from the environment (see deploy/container/entrypoint.sh); the
# scenario is mounted read-only from deploy/scenarios. Lockstep mode: each process waits for the
# data of step k, so the order containers start in does not matter (step_timeout_s is raised to
# cover a slow start).
#
# DDS across containers: each process binds to its container's eth0 address and names every
# other service as a unicast discovery peer (Docker's DNS resolves the names), so discovery does
# not depend on multicast crossing the bridge. Shared memory is off on both vendors (coplan's
# Fast DDS participants are UDPv4 only; Debian's Cyclone DDS is built without it), which is what
# containers without a shared /dev/shm need.
#
# Health: a container is healthy while its process is in its mission loop (healthcheck.sh reads
# the phase the process keeps in COPLAN_HEALTH_FILE); starting or waiting for its peers is not
# healthy yet. `docker compose down` / `stop` sends SIGTERM: every process leaves its loop, the
# mapper writing the outputs of the steps done (its summary says where the mission stopped).
# The network is internal: the mission's traffic stays between its containers.
# deploy/container/check.sh runs this mission under podman and checks all of it.

x-coplan: &coplan
  image: coplan:latest
  build:
    context: ..
    dockerfile: deploy/container/Dockerfile
  networks: [coplan]
  volumes:
    - ./scenarios:/etc/coplan:ro
  restart: "no"
  healthcheck:
    test: ["CMD", "/opt/coplan/bin/healthcheck.sh"]
    interval: 5s
    timeout: 3s
    retries: 2
    start_period: 120s  # runtime.startup_timeout_s: the wait for the mission's peers
  stop_grace_period: 20s  # SIGTERM, then SIGKILL: the mapper writes its outputs well within it

x-env: &env
  COPLAN_CONFIG: /etc/coplan/default.json
  COPLAN_DDS: fast
  COPLAN_DOMAIN: "0"
  COPLAN_INTERFACE: eth0
  COPLAN_PEERS: mapper fusion planner agent0 agent1 agent2 agent3
  # COPLAN_EXTRA_SET: more overrides from the shell, each after a ';' (e.g. ";time.steps=100").
  COPLAN_SET: "runtime.mode=lockstep;runtime.step_timeout_s=60${COPLAN_EXTRA_SET:-}"

services:
  mapper:
    <<: *coplan
    command: ["mapper", "--out", "/out"]
    environment: *env
    volumes:
      - ./scenarios:/etc/coplan:ro
      - coplan-out:/out
  fusion:
    <<: *coplan
    command: ["fusion", "--formation", "0"]
    environment: *env
  planner:
    <<: *coplan
    command: ["planner", "--formation", "0"]
    environment: *env
  agent0:
    <<: *coplan
    command: ["agent", "--id", "0"]
    environment:
      <<: *env
      COPLAN_DDS: cyclone  # agents may run either vendor: the two interoperate
  agent1:
    <<: *coplan
    command: ["agent", "--id", "1"]
    environment: *env
  agent2:
    <<: *coplan
    command: ["agent", "--id", "2"]
    environment: *env
  agent3:
    <<: *coplan
    command: ["agent", "--id", "3"]
    environment: *env

networks:
  coplan:
    driver: bridge
    internal: true

volumes:
  coplan-out:
