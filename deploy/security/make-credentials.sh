#!/usr/bin/env bash
# make-credentials.sh: DDS Security credentials for the processes of one bpe run (openssl).
#
#   deploy/security/make-credentials.sh --out DIR --partition P --domain D
#       (--scenario FILE | --agents N --leader L [--centralized]) [--days N] [--force]
#
# Writes into DIR:
#   ca_cert.pem, ca_key.pem         the run's CA (identity and permissions CA; keep the key private)
#   governance.xml, governance.p7s  what is protected on domain D (signed by the CA)
#   NAME/cert.pem, NAME/key.pem     one identity per process, NAME = world, monitor, record,
#                                   agent-1..N
#   NAME/permissions.xml, .p7s      what NAME may publish and subscribe to (signed by the CA)
#   credentials.txt                 partition, domain and process names they were made for
#
# Permissions bind every process to its own topics and partitions (dds/src/dds_bus.cpp: within
# the run's partition P, samples about agent i travel in P.sensing.i and P.estimate.i, the status
# of sender s in P.status.s, the rest in P; agent ids 0-based on the wire):
#   world     publishes bpe_sensing (P.sensing.*), bpe_truth and bpe_clock (P), its status;
#             reads bpe_command (P) and every status
#   monitor   publishes its status; reads bpe_truth, bpe_clock (P), every estimate (P.estimate.*,
#             and in lockstep the batched copies in P.record.*) and status
#   record    publishes nothing; reads every topic in every partition of the run (bpe-record)
#   agent-i   publishes bpe_estimate only in P.estimate.(i-1) and its lockstep copy for the
#             monitor in P.record.(i-1), bpe_command (P), its status in
#             P.status.(i-1); reads its own sensing P.sensing.(i-1), estimates, clock, status
#   the leader, with --centralized (it hosts the central estimator): also every estimate and
#             record partition, every sensing partition, and the estimator's status P.status.1002
# Nobody else publishes bpe_truth, bpe_clock or bpe_sensing. See deploy/README.md, DDS Security.
set -euo pipefail

usage() { sed -n '2,/^set -e/p' "$0" | grep '^#' | sed 's/^# \{0,1\}//'; exit "${1:-2}"; }
die() { echo "make-credentials.sh: $*" >&2; exit 2; }

OUT="" PARTITION="" DOMAIN="" SCENARIO="" AGENTS="" LEADER="" CENTRAL=0 DAYS=30 FORCE=0
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --partition) PARTITION=$2; shift 2 ;;
    --domain) DOMAIN=$2; shift 2 ;;
    --scenario) SCENARIO=$2; shift 2 ;;
    --agents) AGENTS=$2; shift 2 ;;
    --leader) LEADER=$2; shift 2 ;;
    --centralized) CENTRAL=1; shift ;;
    --days) DAYS=$2; shift 2 ;;
    --force) FORCE=1; shift ;;
    -h|--help) usage 0 ;;
    *) die "unknown argument '$1' (--help)" ;;
  esac
done
command -v openssl >/dev/null || die "openssl is not installed (Debian package openssl)"
[ -n "$OUT" ] || die "--out DIR is required"
[[ "$PARTITION" =~ ^[A-Za-z0-9_][A-Za-z0-9_.-]*$ ]] ||
  die "--partition '$PARTITION': letters, digits, '_', '.', '-' only (no wildcard)"
[[ "$DOMAIN" =~ ^[0-9]+$ ]] && [ "$DOMAIN" -le 230 ] || die "--domain '$DOMAIN': 0..230"
[[ "$DAYS" =~ ^[1-9][0-9]*$ ]] || die "--days '$DAYS': a positive number of days"

if [ -n "$SCENARIO" ]; then
  [ -f "$SCENARIO" ] || die "no such scenario file: $SCENARIO"
  # The process list of the scenario: number of agents, leader, observer kind.
  plan=$(python3 -c '
import sys, yaml
s = yaml.safe_load(open(sys.argv[1]))
print(len(s["agents"]), s["leader"], (s.get("observer") or {}).get("kind", "decentralized"))
' "$SCENARIO" 2>/dev/null) ||
    die "$SCENARIO: cannot read agents, leader and observer kind (needs python3-yaml; or pass --agents N --leader L [--centralized])"
  read -r AGENTS LEADER KIND <<<"$plan"
  [ "$KIND" = centralized ] && CENTRAL=1
fi
[[ "$AGENTS" =~ ^[1-9][0-9]*$ ]] || die "--agents N (or --scenario FILE) is required"
[[ "$LEADER" =~ ^[1-9][0-9]*$ ]] && [ "$LEADER" -le "$AGENTS" ] ||
  die "--leader '$LEADER': an agent id 1..$AGENTS"

if [ -e "$OUT/credentials.txt" ] && [ "$FORCE" -eq 0 ]; then
  die "$OUT already holds credentials (--force to replace them)"
fi
mkdir -p "$OUT"
chmod 700 "$OUT"
cd "$OUT"
OUT=$(pwd)
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

P=$PARTITION
ORG="bpe"
NOT_BEFORE=$(date -u -d '-1 hour' +%Y-%m-%dT%H:%M:%S)
NOT_AFTER=$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)

# Keys: ECDSA P-256 (DDS:Auth:PKI-DH supports RSA-2048 and EC prime256v1).
newkey() { openssl ecparam -name prime256v1 -genkey -noout -out "$1" 2>/dev/null; chmod 600 "$1"; }

newkey ca_key.pem
openssl req -x509 -new -key ca_key.pem -sha256 -days "$DAYS" -subj "/O=$ORG/CN=$ORG run CA $P" \
  -out ca_cert.pem 2>/dev/null

# sign FILE.xml: S/MIME signature by the CA (FILE.p7s), as the access control plugin reads it.
sign() { openssl smime -sign -in "$1.xml" -text -out "$1.p7s" -signer ca_cert.pem -inkey ca_key.pem; }

cat > governance.xml <<XML
<?xml version="1.0" encoding="utf-8"?>
<!-- bpe run on domain $DOMAIN: only authenticated participants join; every topic is
     access controlled, its data encrypted and its submessages signed per receiver. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id>$DOMAIN</id></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN_WITH_ORIGIN_AUTHENTICATION</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
sign governance

# rule publish|subscribe "TOPIC..." PARTITION...: one criteria block.
rule() {
  local kind=$1 topics=$2 t; shift 2
  echo "        <$kind>"
  echo -n "          <topics>"
  for t in $topics; do echo -n "<topic>$t</topic>"; done
  echo "</topics>"
  echo -n "          <partitions>"
  for part in "$@"; do echo -n "<partition>$part</partition>"; done
  echo "</partitions>"
  echo "        </$kind>"
}

# Every process creates all the run's topics (dds_bus.cpp), and Cyclone lets a participant create
# a topic only if its permissions name it: each grant ends with every topic in a partition that
# nobody uses (P.topic-only), which permits creating the topic and reading nothing.
TOPICS="bpe_sensing bpe_estimate bpe_command bpe_truth bpe_clock bpe_status"

# identity NAME RULES: key, certificate signed by the CA, and signed permissions for NAME.
identity() {
  local name=$1 rules=$2 subject="CN=$1,O=$ORG"
  mkdir -p "$name"
  newkey "$name/key.pem"
  openssl req -new -key "$name/key.pem" -sha256 -subj "/O=$ORG/CN=$name" -out "$TMP/$name.csr" \
    2>/dev/null
  openssl x509 -req -in "$TMP/$name.csr" -CA ca_cert.pem -CAkey ca_key.pem -CAcreateserial \
    -sha256 -days "$DAYS" -out "$name/cert.pem" 2>/dev/null
  cat > "$name/permissions.xml" <<XML
<?xml version="1.0" encoding="utf-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>$subject</subject_name>
      <validity><not_before>$NOT_BEFORE</not_before><not_after>$NOT_AFTER</not_after></validity>
      <allow_rule>
        <domains><id>$DOMAIN</id></domains>
$rules
$(rule subscribe "$TOPICS" "$P.topic-only")
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  sign "$name/permissions"
}

identity world "$(
  rule publish bpe_sensing "$P.sensing.*"
  rule publish bpe_truth "$P"
  rule publish bpe_clock "$P"
  rule publish bpe_status "$P.status.1000"
  rule subscribe bpe_command "$P"
  rule subscribe bpe_status "$P.status.*")"
identity monitor "$(
  rule publish bpe_status "$P.status.1001"
  rule subscribe bpe_truth "$P"
  rule subscribe bpe_clock "$P"
  rule subscribe bpe_estimate "$P.estimate.*" "$P.record.*"
  rule subscribe bpe_status "$P.status.*")"
# The recorder's one subscriber is in every partition of the run (record/main.cpp): each of its
# readers needs a grant naming all of them. It publishes nothing.
identity record "$(
  rule subscribe "$TOPICS" "$P" "$P.sensing.*" "$P.estimate.*" "$P.status.*")"
names="world monitor record"
for ((a = 1; a <= AGENTS; a++)); do
  i=$((a - 1))
  if [ "$a" -eq "$LEADER" ] && [ "$CENTRAL" -eq 1 ]; then
    rules=$(
      rule publish bpe_estimate "$P.estimate.*" "$P.record.*"
      rule publish bpe_command "$P"
      rule publish bpe_status "$P.status.$i" "$P.status.1002"
      rule subscribe bpe_sensing "$P.sensing.*"
      rule subscribe bpe_estimate "$P.estimate.*"
      rule subscribe bpe_clock "$P"
      rule subscribe bpe_status "$P.status.*")
  else
    rules=$(
      rule publish bpe_estimate "$P.estimate.$i" "$P.record.$i"
      rule publish bpe_command "$P"
      rule publish bpe_status "$P.status.$i"
      rule subscribe bpe_sensing "$P.sensing.$i"
      rule subscribe bpe_estimate "$P.estimate.*"
      rule subscribe bpe_clock "$P"
      rule subscribe bpe_status "$P.status.*")
  fi
  identity "agent-$a" "$rules"
  names="$names agent-$a"
done
rm -f ca_cert.srl

cat > credentials.txt <<TXT
partition $P
domain $DOMAIN
agents $AGENTS
leader $LEADER
centralized $CENTRAL
valid_until $NOT_AFTER
processes $names
TXT
echo "make-credentials.sh: $AGENTS agent(s) + world + monitor + record, partition $P, domain $DOMAIN, in $OUT"
