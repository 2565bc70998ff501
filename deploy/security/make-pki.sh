#!/usr/bin/env bash
# A mission's DDS Security material (OMG DDS Security 1.1 builtin plugins, both vendors), made
# with Debian's openssl:
#   DIR/identity_ca.pem, DIR/permissions_ca.pem       the two CAs' certificates; their private keys go
#                                                     apart, in CA_DIR (default DIR.ca): a mission
#                                                     reads DIR, which must not hold them
#   DIR/governance.p7s                                discovery, liveliness and every coplan topic
#                                                     encrypted; unauthenticated participants refused
#   DIR/<participant>/{cert.pem,key.pem,permissions.p7s}
#                                                     one identity per process (CN = its participant
#                                                     name, e.g. coplan-agent-2) and its least-privilege
#                                                     grant, signed by the permissions CA (Waypoint:
#                                                     planner F publishes, F's agents read, in
#                                                     partition coplan.formation.F only)
# Participants: every process of the scenario (coplan-launch --print-processes), the launcher's
# watcher (coplan-launch) and an operator identity for coplan-topic (reads every topic, writes none).
#   make-pki.sh --config SCENARIO --out DIR [--ca-dir CA_DIR] [--consensus [--recorder]] [--days N] [--bin BUILD/bin]
# Domains 0..230 (Cyclone DDS refuses a larger id in these documents).
# Re-runnable: the CAs are kept when CA_DIR has them (so existing identities stay valid; keys an
# older make-pki.sh left in DIR/private/ are moved there), every
# identity and document is remade. Private keys are readable by their owner only (0600).
set -euo pipefail
CONFIG="" OUT="" CA_DIR="" CONSENSUS=0 RECORDER="" DAYS=3650
BIN="$(cd "$(dirname "$0")/../.." && pwd)/build/bin"
while [ $# -gt 0 ]; do
  case "$1" in
    --config) CONFIG="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    --ca-dir) CA_DIR="$2"; shift 2 ;;
    --consensus) CONSENSUS=1; shift ;;
    --recorder) RECORDER=--recorder; shift ;;  # the replicated ensemble's recorder (coplan-mapper) too
    --days) DAYS="$2"; shift 2 ;;
    --bin) BIN="$2"; shift 2 ;;
    *) echo "make-pki.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -n "$CONFIG" ] && [ -n "$OUT" ] || { echo "make-pki.sh: --config SCENARIO and --out DIR are required" >&2; exit 2; }
[[ "$DAYS" =~ ^[0-9]+$ ]] && [ "$DAYS" -ge 1 ] || { echo "make-pki.sh: --days must be a positive integer, got '$DAYS'" >&2; exit 2; }
command -v openssl > /dev/null || { echo "make-pki.sh: needs openssl (apt-get install openssl)" >&2; exit 2; }
PROCS="$("$BIN/coplan-launch" --config "$CONFIG" --print-processes $RECORDER)"
umask 077
CA_DIR="${CA_DIR:-${OUT%/}.ca}"
mkdir -p "$OUT" "$CA_DIR"
if [ -d "$OUT/private" ]; then  # an older make-pki.sh kept the CA keys inside DIR
  for f in "$OUT"/private/*; do
    if [ -e "$f" ] && [ ! -e "$CA_DIR/$(basename "$f")" ]; then mv "$f" "$CA_DIR/"; fi
  done
  rm -rf "$OUT/private"
fi
NOT_BEFORE="$(date -u +%Y-%m-%dT%H:%M:%S)"
NOT_AFTER="$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)"

ca() {  # name
  local key="$CA_DIR/$1_key.pem" cert="$OUT/$1.pem"
  if [ ! -f "$key" ] || [ ! -f "$cert" ]; then
    openssl ecparam -name prime256v1 -genkey -noout -out "$key"
    openssl req -x509 -new -key "$key" -sha256 -days "$DAYS" -subj "/CN=coplan mission $1" -out "$cert" 2> /dev/null
  fi
  chmod 0644 "$cert"
}
ca identity_ca
ca permissions_ca

sign() {  # in.xml out.p7s
  openssl smime -sign -in "$1" -text -out "$2" -signer "$OUT/permissions_ca.pem" -inkey "$CA_DIR/permissions_ca_key.pem"
  chmod 0644 "$2"
}

topics() { for t in "$@"; do printf '<topic>coplan/%s</topic>' "$t"; done; }
# A criterion for topics in one partition (pattern): Waypoint travels in its formation's
# partition coplan.formation.F, the topics that name their sender in the sender's coplan.agent.A
# (common/transport/include/coplan/qos.hpp).
in_partition() {  # publish|subscribe "TOPIC..." PARTITION
  [ -n "$2" ] || return 0
  # shellcheck disable=SC2086 # a list of topic names
  printf '<%s><topics>%s</topics><partitions><partition>%s</partition></partitions></%s>' "$1" "$(topics $2)" "$3" "$1"
}
# The topics whose samples name their sender (wire::NamesSender): agent A writes them in
# coplan.agent.A only, so an agent's identity cannot write another agent's reading or status.
SENDER_NAMED=" Measurement AgentStatus ConsensusMsg ReplicaDigest ReplicaHistory "
named() { for t in $1; do case "$SENDER_NAMED" in *" $t "*) printf '%s ' "$t" ;; esac; done; }
unnamed() { for t in $1; do case "$SENDER_NAMED" in *" $t "*) ;; *) printf '%s ' "$t" ;; esac; done; }

cat > "$OUT/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>coplan/*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign "$OUT/governance.xml" "$OUT/governance.p7s"

identity() {  # participant publish-topics subscribe-topics [partitioned criteria [agent-id]]
  local name="$1" dir="$OUT/$1" pub_named sub_named
  pub_named="$(named "$2")"
  sub_named="$(named "$3")"
  if [ -n "$pub_named" ] && [ -z "${5:-}" ]; then
    echo "make-pki.sh: $name would write $pub_named without an agent id" >&2
    exit 1
  fi
  mkdir -p "$dir"
  openssl ecparam -name prime256v1 -genkey -noout -out "$dir/key.pem"
  openssl req -new -key "$dir/key.pem" -subj "/CN=$name" -out "$dir/req.pem" 2> /dev/null
  openssl x509 -req -in "$dir/req.pem" -CA "$OUT/identity_ca.pem" -CAkey "$CA_DIR/identity_ca_key.pem" \
    -CAcreateserial -CAserial "$CA_DIR/identity_ca.srl" -days "$DAYS" -sha256 -out "$dir/cert.pem" 2> /dev/null
  rm -f "$dir/req.pem"
  chmod 0600 "$dir/key.pem"
  chmod 0644 "$dir/cert.pem"
  local pub="" sub="" pub_plain sub_plain
  pub_plain="$(unnamed "$2")"
  sub_plain="$(unnamed "$3")"
  # shellcheck disable=SC2086 # lists of topic names
  [ -n "$pub_plain" ] && pub="<publish><topics>$(topics $pub_plain)</topics></publish>"
  # shellcheck disable=SC2086
  [ -n "$sub_plain" ] && sub="<subscribe><topics>$(topics $sub_plain)</topics></subscribe>"
  pub="$pub$(in_partition publish "$pub_named" "coplan.agent.${5:-}")"
  sub="$sub$(in_partition subscribe "$sub_named" "coplan.agent.*")"
  cat > "$dir/permissions.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        $pub
        $sub
        ${4:-}
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$dir/permissions.xml" "$dir/permissions.p7s"
}

ALL="Measurement AgentStatus CenterEstimate Parameters MapProbe FieldMap Waypoint ConsensusMsg ReplicaDigest ReplicaHistory"
if [ "$CONSENSUS" = 1 ]; then
  # Consensus: the agents are the fusion (one of them publishes the formation's estimate); with the
  # ensemble (replicated) every agent reads every agent's readings and replica digests, and maps.
  AGENT_PUB="Measurement AgentStatus ConsensusMsg CenterEstimate Parameters ReplicaDigest ReplicaHistory FieldMap"
  AGENT_SUB="AgentStatus ConsensusMsg MapProbe Measurement ReplicaDigest ReplicaHistory"
else
  AGENT_PUB="Measurement AgentStatus"
  AGENT_SUB="AgentStatus"
fi
# Every mission process reads AgentStatus: in lockstep the agents' statuses are the mission's step
# (the evidence a sample far ahead is held to, inbound.hpp).
# Every agent may run on a robot (coplan-launch --robots): in its partition coplan.agent.A only, it
# reads its robot's sensor and pose and writes its goals; the robot (coplan-robot-sim, or a stack
# of the user's under that identity) the other way round; so no agent steers another's robot.
robot_side() {  # agent-id: the agent's criteria
  echo "$(in_partition publish MotionGoal "coplan.agent.$1")$(in_partition subscribe SensorReading "coplan.agent.$1")$(in_partition subscribe Pose "coplan.agent.$1")"
}
robot_grants() {  # agent-id: the robot's criteria
  echo "$(in_partition publish SensorReading "coplan.agent.$1")$(in_partition publish Pose "coplan.agent.$1")$(in_partition subscribe MotionGoal "coplan.agent.$1")"
}
# Waypoint per formation: planner F writes, and F's agents read, in partition coplan.formation.F
# only; so a planner (or its stolen identity) cannot steer another formation's agents.
while read -r role index formation; do
  case "$role" in
    agent)
      identity "coplan-agent-$index" "$AGENT_PUB" "$AGENT_SUB" "$(in_partition subscribe Waypoint "coplan.formation.$formation")$(robot_side "$index")" "$index"
      identity "coplan-robot-$index" "" "" "$(robot_grants "$index")" ;;
    fusion) identity "coplan-fusion-$index" "CenterEstimate Parameters" "Measurement AgentStatus" ;;
    planner) identity "coplan-planner-$index" "" "AgentStatus CenterEstimate MapProbe" "$(in_partition publish Waypoint "coplan.formation.$formation")" ;;
    mapper) identity "coplan-mapper" "MapProbe FieldMap" "CenterEstimate Parameters AgentStatus Measurement ReplicaDigest" ;;
  esac
done <<< "$PROCS"
identity coplan-launch "" "AgentStatus"
OPERATOR_ROBOT=""
for t in SensorReading Pose MotionGoal; do OPERATOR_ROBOT="$OPERATOR_ROBOT$(in_partition subscribe "$t" "coplan.agent.*")"; done
identity coplan-topic "" "${ALL/ Waypoint/}" "$(in_partition subscribe Waypoint "coplan.formation.*")$OPERATOR_ROBOT"
# The live view (coplan-foxglove) reads what the operator reads, and writes nothing either.
identity coplan-foxglove "" "${ALL/ Waypoint/}" "$(in_partition subscribe Waypoint "coplan.formation.*")$OPERATOR_ROBOT"
echo "make-pki.sh: mission security material in $OUT ($(echo "$PROCS" | wc -l) processes, coplan-launch, coplan-topic, coplan-foxglove)"
