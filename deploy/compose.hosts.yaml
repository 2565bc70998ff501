# One coplan process per host: an agent container on each robot, the fusion, planner and mapper
# on a base station, all on the hosts' own network (network_mode: host). From the repository root:
#   robot N:       COPLAN_AGENT_ID=N COPLAN_INTERFACE=<this robot's address> COPLAN_PEERS="<every
#                  other host's address>" docker compose -f deploy/compose.hosts.yaml --profile agent up
#   base station:  COPLAN_INTERFACE=<its address> COPLAN_PEERS="<the robots' addresses>"
#                  docker compose -f deploy/compose.hosts.yaml --profile base up
# Every host uses the same scenario (mounted from deploy/scenarios) and the same image. DDS binds
# to COPLAN_INTERFACE only and finds the others by unicast (COPLAN_PEERS: addresses or names);
# nothing is sent anywhere else. The mission starts when every process is found (lockstep: each
# waits up to runtime.startup_timeout_s, 120 s, for its peers), so hosts may boot in any order.
# On a secure mission, mount each host's identity and set COPLAN_SECURITY (docs/DEPLOYING.md, "DDS Security").
# deploy/container/check.sh --hosts runs this file on one machine (every "host" on loopback, in a
# network namespace of its own).

x-coplan: &coplan
  image: coplan:latest
  network_mode: host
  volumes:
    - ./scenarios:/etc/coplan:ro
  restart: "no"
  healthcheck:
    test: ["CMD", "/opt/coplan/bin/healthcheck.sh"]
    interval: 5s
    timeout: 3s
    retries: 2
    start_period: 120s
  stop_grace_period: 20s

x-env: &env
  COPLAN_CONFIG: /etc/coplan/${COPLAN_SCENARIO:-default.json}
  COPLAN_DDS: ${COPLAN_DDS:-fast}
  COPLAN_DOMAIN: ${COPLAN_DOMAIN:-0}
  COPLAN_INTERFACE: ${COPLAN_INTERFACE:?set COPLAN_INTERFACE to this host's address on the mission network}
  COPLAN_PEERS: ${COPLAN_PEERS:?set COPLAN_PEERS to the other hosts' addresses}
  COPLAN_SET: "runtime.mode=lockstep;runtime.step_timeout_s=60${COPLAN_EXTRA_SET:-}"

services:
  agent:
    <<: *coplan
    profiles: [agent]
    # Without COPLAN_AGENT_ID the agent refuses to start (exit 2 naming --id): never a guessed id.
    command: ["agent", "--id", "${COPLAN_AGENT_ID:-COPLAN_AGENT_ID-unset}"]
    environment: *env
  mapper:
    <<: *coplan
    profiles: [base]
    command: ["mapper", "--out", "/out"]
    environment: *env
    volumes:
      - ./scenarios:/etc/coplan:ro
      - coplan-out:/out
  fusion:
    <<: *coplan
    profiles: [base]
    command: ["fusion", "--formation", "0"]
    environment: *env
  planner:
    <<: *coplan
    profiles: [base]
    command: ["planner", "--formation", "0"]
    environment: *env

volumes:
  coplan-out:
