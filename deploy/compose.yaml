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

x-coplan: &coplan
  image: coplan:latest
  build:
    context: ..
    dockerfile: deploy/container/Dockerfile
  networks: [coplan]
  volumes:
    - ./scenarios:/etc/coplan:ro
  restart: "no"

x-env: &env
  COPLAN_CONFIG: /etc/coplan/default.json
  COPLAN_DDS: fast
  COPLAN_DOMAIN: "0"
  COPLAN_INTERFACE: eth0
  COPLAN_PEERS: mapper fusion planner agent0 agent1 agent2 agent3
  COPLAN_SET: runtime.mode=lockstep;runtime.step_timeout_s=60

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

volumes:
  coplan-out:
