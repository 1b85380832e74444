#!/usr/bin/env python3
"""Writes a docker-compose deployment of a scenario, one container per process, and runs it.

  ./bpe compose SCENARIO [--out DIR] [--mode lockstep|realtime] [--discovery unicast|multicast]
                [--seed N] [--rate HZ] [--noise on|off] [--duration S] [--domain D]
                [--partition P] [--start-timeout S] [--results DIR] [--check]
                [--up [--timeout S] [--keep] [--quiet] [--loss SERVICE=P ...]
                      [--kill SERVICE@T ...] [--faults]]

Writes DIR/docker-compose.yml and DIR/cyclonedds/compose-DISCOVERY.xml (DIR: --out, default
out/<scenario name>-compose): a world, a monitor, the leader and one service per follower, each
its own container on the run's own bridge network, Cyclone DDS bound to the container's interface
(eth0). Discovery by unicast to every service by name on an `internal` bridge (no route out of
it; the default), or by SPDP multicast (TTL 1) on a plain bridge (Docker's rules for internal
networks drop multicast). The scenario file and the configuration are mounted read-only; the
monitor writes timeseries.csv, summary.json and network.json into --results (default DIR).
Real time: the vehicles have `restart: on-failure:3`, so a crashed vehicle comes back as a new
incarnation and rejoins the run; lockstep: `restart: "no"` (a lockstep run emulates the fault
schedule's crashes inside the processes; a vehicle that really dies is declared dead by the world
after --dead-timeout and the run goes on without it, as with ./bpe run).

--check compares the files that would be written with those in DIR (exit 1 and a diff if they
differ): tests/containers keeps deploy/docker-compose.yml in sync this way.

--up also runs it (deploy/images.sh: the daemon, the debian:12 base and the runtime image
bpe-runtime:latest from build/<preset>/bin), starts the world last, waits for the run to end (at
most --timeout s once every container is up), writes every container's log into RESULTS/logs/SERVICE.log and the exit codes
into RESULTS/containers.json, reports each exit code and restart count like ./bpe run, and
removes the containers and the network it made. Real time only: --loss SERVICE=P has nftables in
that container's network namespace drop each DDS packet to or from it with probability P (from
before the start); --kill SERVICE@T sends SIGKILL to that container's process T s into the run
(scenario time), which the restart policy answers; --faults applies the scenario's schedule to
the containers: crash and pause by docker, loss, burst_loss and partition by nftables rules in
the vehicles' network namespaces in their windows (the processes then get --substrate netns and
do not emulate them), the other faults stay emulated (deploy/README.md, Faults between
containers). Exit status: 0 when
every process exited 0 and the monitor's verdict says complete, 1 otherwise, 2 for a usage
problem.
"""

import argparse
import difflib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
IMAGE_DEFAULT = "bpe:latest"
# BPE_RUNTIME_IMAGE: another tag for the image --up makes and runs (the tests: one per build tree).
RUNTIME_IMAGE = os.environ.get("BPE_RUNTIME_IMAGE") or "bpe-runtime:latest"
IN_RUN = "/opt/bpe/run"  # the scenario and the configuration, inside each container
IN_OUT = "/opt/bpe/out"  # the monitor's (and the world's t0) output directory
# --faults: written into a vehicle's container once its network namespace has the schedule's
# rules; bpe-entry waits for it (container-entry.sh).
RULES_READY = "/run/bpe/rules-ready"
# One participant per container: indices 0..3 leave room for a process restarted while its
# predecessor's port is still held.
MAX_PARTICIPANT_INDEX = 3
# The participant lease: as on the netns substrate (deploy/README.md), longer than the loopback
# configuration's 3 s so that a partition shorter than it heals without rediscovery. A killed
# process is still reported lost within 1.5 s (the status topic's liveliness lease).
LEASE = "10s"


class UsageError(Exception):
    pass


def fail_at(path, line, problem):
    raise UsageError(f"{path}:{line}: {problem}")


# ---- The scenario: what containers it needs ---------------------------------------------------


def read_scenario(path):
    """(name, number of agents, leader id 1-based): the scenario's own loader checks the rest
    (each container's process refuses a bad scenario with FILE:LINE: problem)."""
    try:
        import yaml
    except ImportError:
        raise UsageError("python3-yaml is needed to read scenarios (apt-get install python3-yaml)")
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as e:
        raise UsageError(f"{path}: {e.strerror}")
    try:
        node = yaml.compose(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        fail_at(path, mark.line + 1 if mark else 1, f"not valid YAML: {getattr(e, 'problem', e)}")
    if node is None or not isinstance(node, yaml.MappingNode):
        fail_at(path, 1, "a scenario is a YAML mapping (name, agents, edges, leader, ...)")
    top = {k.value: (k, v) for k, v in node.value}

    def need(key):
        if key not in top:
            fail_at(path, 1, f"missing key '{key}'")
        return top[key][1]

    name_node = top.get("name", (None, None))[1]
    name = name_node.value if isinstance(name_node, yaml.ScalarNode) else os.path.splitext(
        os.path.basename(path))[0]
    agents = need("agents")
    if not isinstance(agents, yaml.SequenceNode):
        fail_at(path, agents.start_mark.line + 1, "agents must be a list")
    n = len(agents.value)
    if n < 2:
        fail_at(path, agents.start_mark.line + 1, f"agents must list at least 2 agents, got {n}")
    seen = set()
    for a in agents.value:
        ids = [v for k, v in a.value if k.value == "id"] if isinstance(a, yaml.MappingNode) else []
        if not ids:
            fail_at(path, a.start_mark.line + 1, "an agent needs an id")
        try:
            i = int(ids[0].value)
        except ValueError:
            fail_at(path, ids[0].start_mark.line + 1, f"agent id '{ids[0].value}' is not an integer")
        if i < 1 or i > n or i in seen:
            fail_at(path, ids[0].start_mark.line + 1,
                    f"agent id {i} is not in 1..{n} or repeated (the {n} agents are numbered from 1)")
        seen.add(i)
    leader = need("leader")
    try:
        lid = int(leader.value)
    except (ValueError, TypeError):
        fail_at(path, leader.start_mark.line + 1, f"leader '{leader.value}' is not an agent id")
    if lid < 1 or lid > n:
        fail_at(path, leader.start_mark.line + 1, f"leader {lid} is not an agent id (1..{n})")
    return name, n, lid


# The fault kinds that nftables in the containers' network namespaces applies (--faults, real
# time); the processes then run with --substrate netns and leave them out of their link model.
KERNEL_KINDS = ("loss", "burst_loss", "partition")


def scenario_faults(path):
    import yaml
    with open(path, encoding="utf-8") as f:
        doc = yaml.safe_load(f) or {}
    faults = (doc.get("faults") or []) if isinstance(doc, dict) else []
    return [f for f in faults if isinstance(f, dict)] if isinstance(faults, list) else []


def kernel_faults(a):
    """Whether the run's schedule has faults for the kernel (--faults in real time)."""
    return bool(a.faults and a.mode == "realtime" and any(
        f.get("kind") in KERNEL_KINDS for f in scenario_faults(a.scenario)))


def services_of(n, leader):
    """[(service, program, --id or None)] in start order: monitor, vehicles, world."""
    s = [("monitor", "bpe-monitor", None), ("leader", "bpe-leader", leader)]
    s += [(f"agent-{i}", "bpe-agent", i) for i in range(1, n + 1) if i != leader]
    s.append(("world", "bpe-world", None))
    return s


# ---- The files ---------------------------------------------------------------------------------


def cyclone_config(discovery, peers):
    head = """<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Generated by ./bpe compose (deploy/compose.py): Cyclone DDS in one container of a bpe run on
  the run's own bridge network. One participant per container, bound to the container's
  interface (BPE_DDS_INTERFACE, eth0), participant lease {lease}.{what}
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${{BPE_DDS_INTERFACE:-eth0}}"{mc} />
      </Interfaces>
      <AllowMulticast>{allow}</AllowMulticast>{ttl}
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>{maxidx}</MaxAutoParticipantIndex>
"""
    if discovery == "multicast":
        what = ("\n  Discovery by SPDP multicast on the bridge (the bridge is the only network the"
                "\n  containers have; data goes unicast).")
        body = ""
        mc, allow = ' multicast="true"', "spdp"
    else:
        what = ("\n  No multicast: discovery by unicast to every service of the run by name (the"
                "\n  names are resolved once, at start: bpe-entry waits until they resolve).")
        body = "      <Peers>\n" + "".join(f'        <Peer address="{p}" />\n' for p in peers)
        body += "      </Peers>\n"
        mc, allow = "", "false"
    tail = f"""      <LeaseDuration>{LEASE}</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
"""
    ttl = "\n      <MulticastTimeToLive>1</MulticastTimeToLive>" if discovery == "multicast" else ""
    return head.format(lease=LEASE, what=what, mc=mc, allow=allow, ttl=ttl,
                       maxidx=MAX_PARTICIPANT_INDEX) + body + tail


def rel(path, start):
    """PATH as the compose file names it: relative to its folder, when they share more than /."""
    a, s = os.path.abspath(path), os.path.abspath(start)
    if os.path.commonpath([a, s]) == "/":
        return a
    r = os.path.relpath(a, s)
    return r if r.startswith(".") else "./" + r


def quote(s):
    return json.dumps(s)  # a YAML double-quoted scalar


def compose_file(a, name, n, leader, config_rel, scenario_rel, results_rel, dockerfile_ctx,
                 command_line):
    services = services_of(n, leader)
    names = [s for s, _, _ in services]
    realtime = a.mode == "realtime"
    common = ["/opt/bpe/run/scenario.yaml", "--mode", a.mode, "--domain", str(a.domain),
              "--partition", a.partition]
    if kernel_faults(a):
        common += ["--substrate", "netns"]  # the kernel's rules, not the processes, drop
    for opt, val in (("--rate", a.rate), ("--noise", a.noise), ("--seed", a.seed),
                     ("--duration", a.duration), ("--start-timeout", a.start_timeout)):
        if val is not None:
            common += [opt, str(val)]
    out = []
    w = out.append
    w(f"# Generated by: {command_line}")
    w("# Do not edit: generate it again (deploy/compose.py; deploy/README.md, Containers).")
    w(f"# {name}: {n} agents (leader {leader}), {a.mode}, discovery by {a.discovery}: one container")
    w("# per process on the run's own bridge network. Run it with")
    w("#   ./bpe compose ... --up          (builds the runtime image from build/release/bin)")
    w("# or with the image built from source (deploy/Dockerfile):")
    w("#   docker-compose -f docker-compose.yml up --build; docker-compose -f docker-compose.yml down")
    w("# BPE_IMAGE picks another image, BPE_UID/BPE_GID the user the processes run as (outputs).")
    if kernel_faults(a):
        w("# --faults: the processes get --substrate netns and do not emulate the schedule's loss,")
        w("# burst_loss and partition faults: nftables rules that ./bpe compose --up --faults puts")
        w("# into the containers' network namespaces drop the packets (plain docker-compose up")
        w("# applies none of them).")
    w('version: "3.8"')
    w("")
    w("x-bpe: &bpe")
    w(f"  image: ${{BPE_IMAGE:-{IMAGE_DEFAULT}}}")
    w('  user: "${BPE_UID:-0}:${BPE_GID:-0}"')
    w("  networks: [bpe]")
    w("  environment:")
    w(f"    CYCLONEDDS_URI: file://{IN_RUN}/cyclonedds.xml")
    w("    BPE_DDS_INTERFACE: eth0")
    if a.discovery == "unicast":
        w(f"    BPE_WAIT_FOR: {quote(' '.join(names))}")
    w("")
    w("services:")
    for svc, prog, ident in services:
        vehicle = ident is not None
        cmd = ["bpe-entry", prog] + common
        if vehicle:
            cmd += ["--id", str(ident)]
        volumes = [f"{scenario_rel}:{IN_RUN}/scenario.yaml:ro",
                   f"{config_rel}:{IN_RUN}/cyclonedds.xml:ro"]
        if svc == "monitor":
            cmd += ["--out", IN_OUT]
        if svc == "monitor" or (svc == "world" and realtime):
            volumes.append(f"{results_rel}:{IN_OUT}")
        if svc == "world" and realtime:
            cmd += ["--t0-file", f"{IN_OUT}/t0"]  # scenario t = 0 on the wall clock (faults)
        w(f"  {svc}:")
        w("    <<: *bpe")
        if svc == "world":
            w("    build:")
            w(f"      context: {dockerfile_ctx}")
            w("      dockerfile: deploy/Dockerfile")
        else:
            w("    depends_on: [world]  # created after the world's image is built")
        w(f"    hostname: {svc}")
        w(f"    restart: {quote('on-failure:3' if realtime and vehicle else 'no')}")
        if vehicle and kernel_faults(a):
            # bpe-entry waits for the schedule's rules in the container's network namespace.
            w("    environment:")
            w(f"      CYCLONEDDS_URI: file://{IN_RUN}/cyclonedds.xml")
            w("      BPE_DDS_INTERFACE: eth0")
            if a.discovery == "unicast":
                w(f"      BPE_WAIT_FOR: {quote(' '.join(names))}")
            w(f"      BPE_WAIT_RULES: {RULES_READY}")
            w(f"    tmpfs: [{os.path.dirname(RULES_READY)}]  # anew at each start")
        w("    volumes:")
        for v in volumes:
            w(f"      - {quote(v)}")
        w("    command: [" + ", ".join(quote(c) for c in cmd) + "]")
    w("")
    w("networks:")
    w("  bpe:")
    w("    driver: bridge")
    if a.discovery == "unicast":
        w("    internal: true  # the run's own network: no route to the host's or any other")
    else:
        w("    # Not `internal`: Docker's isolation rules of an internal network drop multicast")
        w("    # between its containers. Cyclone DDS is bound to eth0 (this bridge) with a")
        w("    # multicast TTL of 1, so nothing of the run leaves it.")
    return "\n".join(out) + "\n"


def display_path(p):
    """A path as the regeneration command line shows it: relative to the repository if in it."""
    a = os.path.abspath(p)
    if os.path.commonpath([a, ROOT]) == ROOT:
        return os.path.relpath(a, ROOT)
    return a


def generate(a):
    """{path: content} of the deployment of a.scenario."""
    name, n, leader = read_scenario(a.scenario)
    out_dir = a.out or os.path.join("out", f"{name}-compose")
    results = a.results or out_dir
    config_path = os.path.join(out_dir, "cyclonedds", f"compose-{a.discovery}.xml")
    cmd = ["./bpe", "compose", display_path(a.scenario), "--out", display_path(out_dir)]
    if a.results:
        cmd += ["--results", display_path(a.results)]
    for opt in ("mode", "discovery"):
        if getattr(a, opt) != DEFAULTS[opt]:
            cmd += [f"--{opt}", getattr(a, opt)]
    for opt in ("seed", "rate", "noise", "duration", "domain", "partition", "start_timeout"):
        v = getattr(a, opt)
        if v is not None and v != DEFAULTS.get(opt):
            cmd += ["--" + opt.replace("_", "-"), str(v)]
    if kernel_faults(a):
        cmd += ["--faults", "--up"]
    peers = [s for s, _, _ in services_of(n, leader)]
    files = {
        os.path.join(out_dir, "docker-compose.yml"):
            compose_file(a, name, n, leader, rel(config_path, out_dir), rel(a.scenario, out_dir),
                         rel(results, out_dir), rel(ROOT, out_dir), " ".join(cmd)),
        config_path: cyclone_config(a.discovery, peers),
    }
    return files, out_dir, results, name, n, leader


# ---- Running it (--up) -------------------------------------------------------------------------


def log(msg):
    print(f"bpe compose: {msg}", flush=True)


def run(cmd, check=True, **kw):
    """CMD's result; stdout and stderr apart (docker-compose warns on stderr)."""
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
    if check and r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed (exit {r.returncode}):\n"
                           f"{(r.stdout + r.stderr).strip()}")
    return r


def container_states(ids):
    """{service: state} of the containers {service: id}, in one docker call (a docker CLI call
    costs tens of ms of CPU: the poll stays cheap on a loaded machine)."""
    if not ids:
        return {}
    r = run(["docker", "inspect", "-f",
             "{{.Id}} {{.State.Status}} {{.State.ExitCode}} {{.RestartCount}} {{.State.Pid}} "
             "{{.State.OOMKilled}} ip={{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}"]
            + list(ids.values()), check=False)
    by_id = {}
    for line in r.stdout.splitlines():
        f = line.split()
        if len(f) == 7:
            by_id[f[0]] = {"status": f[1], "code": int(f[2]), "restarts": int(f[3]),
                           "pid": int(f[4]), "oom": f[5] == "true", "ip": f[6][3:]}
    return {svc: next((v for k, v in by_id.items() if k.startswith(cid)), None)
            for svc, cid in ids.items()}


def project_containers(project):
    """{service: container id} of a compose project, stopped ones included."""
    r = run(["docker", "ps", "-a", "--filter", f"label=com.docker.compose.project={project}",
             "--format", '{{.ID}} {{.Label "com.docker.compose.service"}}'], check=False)
    return {f[1]: f[0] for f in (line.split() for line in r.stdout.splitlines()) if len(f) == 2}


def remove_project(project):
    """Removes the containers and networks of a compose project (by their labels)."""
    label = f"label=com.docker.compose.project={project}"
    cids = run(["docker", "ps", "-aq", "--filter", label], check=False).stdout.split()
    if cids:
        log(f"removing {len(cids)} container(s) of an earlier run of project {project}")
        run(["docker", "rm", "-f"] + cids, check=False)
    nets = run(["docker", "network", "ls", "-q", "--filter", label], check=False).stdout.split()
    if nets:
        run(["docker", "network", "rm"] + nets, check=False)


def dds_ports(domain):
    base = 7400 + 250 * domain
    return f"{base}-{base + 249}"


def nsenter_nft(pid, script):
    """nft -f - in the network namespace of the process PID (a container's)."""
    r = subprocess.run(["nsenter", "-t", str(pid), "-n", "nft", "-f", "-"], input=script,
                       text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if r.returncode != 0:
        raise RuntimeError(f"nft in the namespace of pid {pid} failed: {r.stdout.strip()}")


def loss_rules(p, domain):
    """Drops each DDS packet (UDP of the run's domain ports, nothing else: not DNS) to or from
    the container with probability p."""
    ppm = int(round(p * 1_000_000))
    ports = dds_ports(domain)
    return f"""table inet bpe_faults {{
  chain in {{ type filter hook input priority 0; policy accept;
    udp dport {ports} numgen random mod 1000000 < {ppm} counter drop
  }}
  chain out {{ type filter hook output priority 0; policy accept;
    udp dport {ports} numgen random mod 1000000 < {ppm} counter drop
  }}
}}
"""


def nft_counters(pid):
    r = subprocess.run(["nsenter", "-t", str(pid), "-n", "nft", "list", "table", "inet",
                        "bpe_faults"], text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    return [int(m) for m in re.findall(r"counter packets (\d+)", r.stdout)]


# ---- The schedule's network faults, by nftables in the containers' network namespaces --------


def secs(t):
    return "the end" if t is None else f"{t:.2f} s"


def network_faults(path, n, duration):
    """[{index, kind, spec, from, until (None: to the end), pairs}] of the scenario's loss,
    burst_loss and partition faults; pairs: the directed vehicle pairs (1-based from, to) whose
    DDS traffic the fault drops, as on bpe-launch's netns substrate (launcher/netns.cpp,
    fault_pairs): loss and burst_loss their links (all: every ordered pair), partition every
    ordered pair of vehicles in different groups. The processes' loader checks the rest."""
    out = []
    for i, f in enumerate(scenario_faults(path)):
        kind = f.get("kind")
        if kind not in KERNEL_KINDS:
            continue
        try:
            t_from = float(f.get("from", 0))
            until = f.get("until")
            until = None if until is None or float(until) >= duration else float(until)
            pairs = []
            if kind == "partition":
                group = {}
                for g, members in enumerate(f["groups"]):
                    for m in members:
                        group[int(m)] = g
                pairs = [(x, y) for x in range(1, n + 1) for y in range(1, n + 1)
                         if x != y and x in group and y in group and group[x] != group[y]]
            elif f.get("links", "all") == "all":
                pairs = [(x, y) for x in range(1, n + 1) for y in range(1, n + 1) if x != y]
            else:
                for x, y in f["links"]:
                    if int(x) != int(y) and 1 <= int(x) <= n and 1 <= int(y) <= n and \
                            (int(x), int(y)) not in pairs:
                        pairs.append((int(x), int(y)))
        except (KeyError, TypeError, ValueError) as e:
            raise UsageError(f"{path}: fault {i + 1} ({kind}): cannot read it ({e}); bpe-sim "
                             f"{path} names the problem")
        out.append({"index": i, "kind": kind, "spec": f, "from": t_from, "until": until,
                    "pairs": pairs})
    return out


def describe(nf):
    return f"{nf['kind']} {secs(nf['from'])} to {secs(nf['until'])}"


def chance(p):
    return f"numgen random mod 1000000 < {int(round(min(max(float(p), 0.0), 1.0) * 1e6))}"


class KernelFaults:
    """The schedule's loss, burst_loss and partition faults of a run as nftables rules in the
    network namespaces of the vehicles' containers. A packet of the directed pair (a, b) is
    looked at when it reaches b: table `inet bpe_schedule` of b's namespace has, per fault that
    concerns b, the set f<i>_from of the senders' addresses, the counters f<i>_cross (every DDS
    packet from them, in the window or not) and f<i>_dropped, and the chain f<i>_on that the
    window fills (the rules of bpe-launch's switch, launcher/netns.cpp, keyed on the source
    address alone). Only UDP to the run's DDS ports is looked at (never DNS). The namespace of
    each incarnation of a container is held open (a file descriptor of /proc/PID/ns/net), so
    that its counters can still be read after its process has ended; a new incarnation (a
    restart) gets the table, and the rules of the windows open then, as soon as it is seen."""

    TABLE = "inet bpe_schedule"

    def __init__(self, faults, service_of, domain, h, vehicles):
        self.faults = faults
        self.service_of = service_of
        self.ports = dds_ports(domain)
        self.h = h
        self.vehicles = vehicles  # every vehicle's service: each waits for RULES_READY
        self.receivers = sorted({service_of(b) for f in faults for _, b in f["pairs"]})
        self.senders = sorted({service_of(a) for f in faults for a, _ in f["pairs"]})
        self.ips = {}  # service: its address on the run's bridge
        self.pid = {}  # service: the pid of its incarnation whose namespace has the rules
        self.held = []  # (service, pid, fd) of every namespace that got the table
        self.active = set()  # indices of the faults whose window is open
        self.ready = {}  # fd: an `nft -f -` started in that namespace, waiting for its script

    def sources(self, f, svc):
        return sorted({self.ips[self.service_of(a)] for a, b in f["pairs"]
                       if self.service_of(b) == svc and self.service_of(a) in self.ips})

    def mine(self, svc):
        return [f for f in self.faults if any(self.service_of(b) == svc for _, b in f["pairs"])]

    def sets(self, svc):
        s = ""
        for f in self.mine(svc):
            c = f"f{f['index']}"
            s += f"flush set {self.TABLE} {c}_from\n"
            src = self.sources(f, svc)
            if src:
                s += f"add element {self.TABLE} {c}_from {{ {', '.join(src)} }}\n"
        return s

    def table(self, svc):
        t = f"table {self.TABLE} {{\n"
        for f in self.mine(svc):
            c = f"f{f['index']}"
            t += f"  set {c}_from {{ type ipv4_addr; }}\n"
            if f["kind"] == "burst_loss":
                # The bad state of a sender: an element that expires after the mean burst,
                # 1 / p_leave samples of h.
                ms = max(1, round(1000 * self.h / max(float(f["spec"]["p_leave"]), 1e-9)))
                t += f"  set {c}_bad {{ type ipv4_addr; flags dynamic, timeout; timeout {ms}ms; }}\n"
            t += f"  counter {c}_cross {{}}\n  counter {c}_dropped {{}}\n"
        t += "  chain in {\n    type filter hook input priority 0; policy accept;\n"
        for f in self.mine(svc):
            t += f"    udp dport {self.ports} jump f{f['index']}\n"
        t += "  }\n"
        for f in self.mine(svc):
            c = f"f{f['index']}"
            t += (f"  chain {c} {{\n    ip saddr != @{c}_from return\n"
                  f"    counter name {c}_cross\n    jump {c}_on\n  }}\n  chain {c}_on {{\n  }}\n")
        return t + "}\n" + self.sets(svc)

    def window(self, f, on):
        c = f"f{f['index']}"
        if not on:
            s = f"flush chain {self.TABLE} {c}_on\n"
            return s + (f"flush set {self.TABLE} {c}_bad\n" if f["kind"] == "burst_loss" else "")
        add = f"add rule {self.TABLE} {c}_on "
        drop = f" counter name {c}_dropped drop\n"
        spec = f["spec"]
        if f["kind"] == "partition":
            return add + drop.lstrip()
        if f["kind"] == "loss":
            return add + chance(spec["p"]) + drop
        # burst_loss: in the bad state drop with p_bad; in the good state enter the bad one with
        # p_enter (this packet then counts as bad), else drop with p_good.
        bad = f"ip saddr @{c}_bad "
        return (add + bad + chance(spec["p_bad"]) + drop + add + bad + "return\n" +
                add + chance(spec["p_enter"]) + f" add @{c}_bad {{ ip saddr }} " +
                chance(spec["p_bad"]) + drop + add + bad + "return\n" +
                add + chance(spec.get("p_good", 0)) + drop)

    def current_fd(self, svc):
        for s, pid, fd in reversed(self.held):
            if s == svc and pid == self.pid.get(svc):
                return fd
        return None

    def spawn(self, fd):
        return subprocess.Popen(
            ["nsenter", f"--net=/proc/self/fd/{fd}", "nft", "-f", "-"], pass_fds=(fd,),
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)

    def prepare(self):
        """Starts, ahead of an action, one `nft -f -` per namespace held, waiting for its
        script on stdin: at the action's time only the script is written (starting nsenter and
        nft costs 0.1-0.3 s on a loaded 2-core machine)."""
        for _, _, fd in self.held:
            if fd not in self.ready:
                self.ready[fd] = self.spawn(fd)

    def nft_all(self, jobs):
        """[(service, fd, script)]: `nft -f -` with each script in the namespace fd, all at
        once (on the processes prepare() started, if any). Returns ({fd: output}, [problems])."""
        procs = []
        for svc, fd, script in jobs:
            if not script:
                continue
            pr = self.ready.pop(fd, None) or self.spawn(fd)
            try:
                pr.stdin.write(script)
                pr.stdin.close()
            except BrokenPipeError:  # it failed already: its output says why
                pass
            procs.append((svc, fd, pr))
        outputs, failed = {}, []
        for svc, fd, pr in procs:
            outputs[fd] = pr.stdout.read()
            pr.wait()
            if pr.returncode != 0:
                failed.append(f"{svc}: {outputs[fd].strip()}")
        return outputs, failed

    def apply(self, scripts):
        """nft -f - in the current namespace of each service, all at once; the problems."""
        return self.nft_all([(svc, self.current_fd(svc), script) for svc, script in
                             scripts.items() if self.current_fd(svc) is not None])[1]

    def totals(self, outputs):
        tot = {f["index"]: [0, 0] for f in self.faults}
        for out in outputs.values():
            for i, what, packets in re.findall(
                    r"counter\s+f(\d+)_(cross|dropped)\s*\{\s*packets\s+(\d+)", out):
                if int(i) in tot:
                    tot[int(i)][0 if what == "cross" else 1] += int(packets)
        return tot

    def attach(self, svc, pid, ip):
        """A (new) incarnation of a vehicle's container: its address, and for a receiver its
        namespace held open and the table with the rules of the open windows. Returns the
        problems (empty: done)."""
        if pid <= 0 or self.pid.get(svc) == pid:
            return []
        moved = ip and self.ips.get(svc) not in (None, ip)
        if ip:
            self.ips[svc] = ip
        self.pid[svc] = pid
        problems = []
        scripts = {}
        if svc in self.receivers:
            try:
                fd = os.open(f"/proc/{pid}/ns/net", os.O_RDONLY)
                self.held.append((svc, pid, fd))
                scripts[svc] = self.table(svc) + "".join(
                    self.window(f, True) for f in self.mine(svc) if f["index"] in self.active)
            except OSError as e:
                problems.append(f"{svc}: its network namespace (pid {pid}): {e.strerror}")
        if moved:  # the others' sets name it by its old address
            for r in self.receivers:
                if r != svc and r in self.pid:
                    scripts[r] = self.sets(r)
        problems += self.apply(scripts)
        try:  # bpe-entry may start the process now (on the container's own tmpfs)
            with open(f"/proc/{pid}/root{RULES_READY}", "w", encoding="utf-8") as f:
                f.write("rules in\n")
        except OSError as e:
            problems.append(f"{svc}: cannot write {RULES_READY} into its container: {e.strerror}")
        return problems

    def set_window(self, f, on):
        """Opens (on) or closes the window of fault f in every namespace concerned. Returns the
        counters {fault index: [cross, dropped]} just before the rules change (read by the same
        nft call, whose listing runs before its rules are committed), those just after (off:
        read again; on: None), and the problems."""
        (self.active.add if on else self.active.discard)(f["index"])
        jobs = []
        for svc, pid, fd in self.held:
            script = f"list counters table {self.TABLE}\n"
            if pid == self.pid.get(svc) and f in self.mine(svc):
                script += self.window(f, on)
            jobs.append((svc, fd, script))
        outputs, problems = self.nft_all(jobs)
        self.changed_at = time.time()  # every namespace's rules changed by then
        return self.totals(outputs), (None if on else self.counters()), problems

    def counters(self):
        """{fault index: [cross, dropped]} summed over every namespace held (every incarnation),
        read all at once."""
        return self.totals(self.nft_all(
            [(svc, fd, f"list counters table {self.TABLE}\n") for svc, _, fd in self.held])[0])

    def counters_line(self, f, tot, after=None):
        c = tot.get(f["index"], ["?", "?"])
        line = (f"nftables counters of fault {f['index'] + 1}: {c[0]} DDS packets between its "
                f"vehicles, {c[1]} dropped")
        if after is not None:
            c = after.get(f["index"], ["?", "?"])
            line += f" (just after: {c[0]} packets, {c[1]} dropped)"
        return line

    def close(self):
        for pr in self.ready.values():  # an empty script: nft does nothing
            pr.communicate("")
        self.ready = {}
        for _, _, fd in self.held:
            os.close(fd)
        self.held = []


def fault_actions(a, leader, net=(), duration=0.0):
    """[(t, kind, service, arg)] from --loss, --kill and (--faults) the scenario's schedule; net:
    its network faults (network_faults), whose windows become net_on / net_off actions."""
    def service_of(agent):
        return "leader" if int(agent) == leader else f"agent-{int(agent)}"

    acts = []
    for spec in a.loss or []:
        svc, _, p = spec.partition("=")
        acts.append((0.0, "loss", svc, float(p)))
    for spec in a.kill or []:
        svc, _, t = spec.partition("@")
        acts.append((float(t), "kill", svc, None))
    if a.faults:
        for f in scenario_faults(a.scenario):
            kind = f.get("kind")
            if kind == "crash":
                svc = service_of(f["agent"])
                acts.append((float(f["at"]), "crash", svc, f.get("restart")))
                if f.get("restart") is not None:
                    acts.append((float(f["restart"]), "restart", svc, None))
            elif kind == "pause":
                acts.append((float(f["from"]), "pause", service_of(f["agent"]), None))
                acts.append((float(f["until"]), "unpause", service_of(f["agent"]), None))
            elif kind not in KERNEL_KINDS:
                log(f"--faults: a '{kind}' fault stays emulated by the processes (the containers "
                    "get crash and pause; nftables loss, burst_loss and partition)")
        for nf in net:
            if nf["from"] >= duration:
                log(f"--faults: fault {nf['index'] + 1} ({describe(nf)}) starts at or after the "
                    f"end of the run ({duration:.2f} s): never applied")
            elif not nf["pairs"]:
                log(f"--faults: fault {nf['index'] + 1} ({describe(nf)}) concerns no pair of "
                    "vehicles: nothing to drop")
            else:
                acts.append((nf["from"], "net_on", None, nf))
                if nf["until"] is not None:
                    acts.append((nf["until"], "net_off", None, nf))
    # At one instant the ends first (bpe-launch's order): a window that ends where the next
    # begins frees the vehicle.
    return sorted(acts, key=lambda x: (x[0], x[1] not in ("unpause", "restart", "net_off")))


def attach_new(kf, states, origin):
    """Gives the rules to each vehicle container whose process kf has not seen yet (a restart:
    a new network namespace; its address may have changed too)."""
    for svc, st in states.items():
        if st and st["status"] == "running" and st["pid"] > 0 and svc in kf.vehicles and \
                kf.pid.get(svc) != st["pid"]:
            problems = kf.attach(svc, st["pid"], st["ip"])
            when = f"t = {time.time() - origin:.3f} s: " if origin is not None else ""
            opened = ", ".join(str(i + 1) for i in sorted(kf.active)) or "none"
            what = (f"its rules put in (open windows: fault {opened})" if svc in kf.receivers
                    else "the others' rules name its address" if svc in kf.senders
                    else "no fault concerns it")
            if problems:
                what = "warning: the rules could not be put in: " + "; ".join(problems)
            log(f"{when}{svc}: a new incarnation (pid {st['pid']}, address {st['ip']}): {what}")


def compose_up(a, out_dir, results, name, n, leader):
    compose = shutil.which("docker-compose")
    if not compose or not shutil.which("docker"):
        raise UsageError("--up needs docker and docker-compose (./bpe installs docker.io and "
                         "docker-compose)")
    services = [s for s, _, _ in services_of(n, leader)]
    import yaml
    with open(a.scenario, encoding="utf-8") as f:
        doc = yaml.safe_load(f) or {}
    dur = a.duration if a.duration is not None else float(doc.get("duration", 10))
    h = 1.0 / (a.rate or float((doc.get("sensing") or {}).get("rate", 100)))
    net = network_faults(a.scenario, n, dur) if kernel_faults(a) else []
    actions = fault_actions(a, leader, net, dur)
    kf = None
    if kernel_faults(a) or any(k == "loss" for _, k, _, _ in actions):
        for tool in ("nft", "nsenter"):
            if not shutil.which(tool):
                raise UsageError(f"--loss and the schedule's network faults (--faults) need {tool} "
                                 "(apt-get install nftables util-linux)")
        if os.getuid() != 0:
            raise UsageError("--loss and the schedule's network faults (--faults) need root "
                             "(nftables in the containers' network namespaces)")
    if kernel_faults(a):
        kf = KernelFaults([x[3] for x in actions if x[1] == "net_on"],
                          lambda i: "leader" if i == leader else f"agent-{i}", a.domain, h,
                          [svc for svc in services if svc not in ("world", "monitor")])
    netblock = doc.get("network") or {}
    if a.faults and a.mode == "realtime" and (netblock.get("links") or any(
            float(v or 0) > 0 for part in ("sensing", "neighbor")
            for v in (netblock.get(part) or {}).values())):
        log("--faults: the scenario's network: block (latency, jitter, loss of each sample) stays "
            "emulated by the processes")
    bin_dir = a.bin_dir or os.path.join(ROOT, "build", os.environ.get("BPE_PRESET", "release"),
                                        "bin")
    t_img = time.monotonic()
    r = subprocess.run(["bash", os.path.join(HERE, "images.sh"), "runtime", bin_dir])
    if r.returncode != 0:
        raise RuntimeError("the runtime image could not be made (deploy/images.sh above)")
    log(f"image {RUNTIME_IMAGE} ready in {time.monotonic() - t_img:.1f} s")

    project = a.project or f"bpe{os.getpid()}"
    os.makedirs(os.path.join(results, "logs"), exist_ok=True)
    for stale in ("timeseries.csv", "summary.json", "network.json", "t0"):
        if os.path.exists(os.path.join(results, stale)):
            os.remove(os.path.join(results, stale))
    uid = int(os.environ.get("SUDO_UID", os.getuid()))
    gid = int(os.environ.get("SUDO_GID", os.getgid()))
    if os.getuid() == 0:
        for d in (results, os.path.join(results, "logs")):
            os.chown(d, uid, gid)
    env = dict(os.environ, BPE_IMAGE=RUNTIME_IMAGE, BPE_UID=str(uid), BPE_GID=str(gid))
    base = [compose, "--ansi", "never", "-p", project, "-f", os.path.join(out_dir, "docker-compose.yml")]
    limit = a.timeout or ((120 + 20 * dur) if a.mode == "lockstep" else (60 + dur))
    log(f"{name}: {n} agents, {a.mode}, discovery by {a.discovery}, project {project}, "
        f"{len(services)} containers; outputs in {results}")
    stop = {"sig": None}

    def on_signal(sig, _):
        stop["sig"] = sig

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    t0 = time.monotonic()
    states = {}
    follower = None
    crashed_for_good = set()  # crashed by the schedule, not restarted: exit 137 is no failure
    paused = set()  # paused by the schedule until a time the run did not reach
    applied_loss, loss_counters = {}, {}
    remove_project(project)  # what an interrupted run of the same project left
    try:
        # The world last (it starts the run once every other process is up): what has to be in
        # place before the start (loss rules) goes in between.
        def up(svcs):
            r = run(base + ["up", "-d", "--no-build", "--no-deps"] + svcs, check=False, env=env)
            if r.returncode != 0:
                raise RuntimeError(f"docker-compose up failed:\n{(r.stdout + r.stderr).strip()}")

        up([svc for svc in services if svc != "world"])
        ids = project_containers(project)
        missing = [svc for svc in services if svc not in ids and svc != "world"]
        if missing:
            raise RuntimeError(f"no container for service(s) {', '.join(missing)}")
        states = container_states(ids)
        while pending_loss := [x for x in actions if x[1] == "loss"]:
            _, _, svc, p = pending_loss[0]
            actions.remove(pending_loss[0])
            pid = states[svc]["pid"] if states.get(svc) else 0
            if pid <= 0:
                raise RuntimeError(f"{svc} is not running: cannot add its loss rules")
            nsenter_nft(pid, loss_rules(p, a.domain))
            applied_loss[svc] = pid
            log(f"{svc}: nftables in its network namespace drops {100 * p:g}% of the DDS "
                f"packets (UDP {dds_ports(a.domain)}) in and out, from before the start")
        if kf:
            for svc in kf.vehicles:
                if states.get(svc) and states[svc]["ip"]:
                    kf.ips[svc] = states[svc]["ip"]
            for svc in kf.vehicles:
                st = states.get(svc)
                if not st or st["pid"] <= 0:
                    raise RuntimeError(f"{svc} is not running: cannot add its fault rules")
                problems = kf.attach(svc, st["pid"], st["ip"])
                if problems:
                    raise RuntimeError("nftables rules of the schedule: " + "; ".join(problems))
            log(f"the schedule's network faults: table {kf.TABLE} in the network namespaces of "
                f"{', '.join(kf.receivers) or 'no container'} (before the start), each dropping "
                f"at its input the DDS packets (UDP {kf.ports}) of the senders a fault concerns, "
                "in the fault's window on the world's clock; the processes do not emulate these "
                "faults (--substrate netns)")
            for nf in kf.faults:
                log(f"  fault {nf['index'] + 1} ({describe(nf)}): {len(nf['pairs'])} directed "
                    "vehicle pair(s)")
        up(["world"])
        ids = project_containers(project)
        if "world" not in ids:
            raise RuntimeError("no container for service world")
        log(f"up in {time.monotonic() - t0:.1f} s")
        if not a.quiet:
            follower = subprocess.Popen(["docker", "logs", "-f", ids["monitor"]])
        origin = None
        pending = list(actions)
        world_done = None
        polled = -1.0
        t_up = time.monotonic()  # --timeout counts from here: `up` of many containers is slow
        while True:
            now = time.monotonic()
            # The containers' states every 0.5 s, except just before an action is due (a docker
            # call takes tens of ms, more on a loaded machine).
            due_soon = pending and origin is not None and \
                pending[0][0] - (time.time() - origin) < 0.5
            if now - polled >= 0.5 and not due_soon:
                states = container_states(ids)
                polled = now
                for svc, pid in applied_loss.items():  # read while its namespace exists
                    if states[svc] and states[svc]["pid"] == pid:
                        loss_counters[svc] = nft_counters(pid) or loss_counters.get(svc)
                if kf:
                    attach_new(kf, states, origin)
            core_done = all(states[s] and states[s]["status"] == "exited"
                            for s in ("world", "monitor"))
            if core_done and world_done is None:
                world_done = now
                for svc in sorted(paused):  # nothing of the run is left to pause for
                    run(["docker", "unpause", ids[svc]], check=False)
                    log(f"the world has finished: {svc} unpaused")
                paused.clear()
            vehicles_done = all(st and st["status"] == "exited" for st in states.values())
            if vehicles_done:
                break
            if world_done is not None and now - world_done > 20:
                log("the world and the monitor have finished; stopping the vehicles still running")
                break
            if now - t_up > limit:
                log(f"timeout ({limit:.0f} s): stopping every container")
                break
            if stop["sig"] is not None:
                log(f"{signal.Signals(stop['sig']).name}: stopping every container")
                break
            # The schedule, on the world's clock.
            if pending and origin is None:
                try:
                    with open(os.path.join(results, "t0"), encoding="utf-8") as f:
                        origin = float(f.read().strip())
                    log(f"t = {time.time() - origin:.3f} s: the world's t = 0 read (RESULTS/t0); "
                        f"the schedule's {len(pending)} action(s) follow on its clock")
                except (OSError, ValueError):
                    pass
            if kf and pending and pending[0][1] in ("net_on", "net_off") and due_soon:
                kf.prepare()
            while pending and origin is not None and time.time() - origin >= pending[0][0]:
                t, kind, svc, arg = pending.pop(0)
                if kind in ("net_on", "net_off"):
                    on = kind == "net_on"
                    # The counters just before the rules go in and just after they come out:
                    # nothing is dropped outside those two readings.
                    t_call = time.time() - origin
                    before, after, problems = kf.set_window(arg, on)
                    log(f"t = {t_call:.3f} s: network fault {'on' if on else 'off'} (fault "
                        f"{arg['index'] + 1}, {describe(arg)}, due at {t:.2f} s; rules "
                        f"{'in' if on else 'out'} within {1000 * (kf.changed_at - origin - t_call):.0f}"
                        f" ms): {len(arg['pairs'])} directed vehicle pair(s); "
                        + kf.counters_line(arg, before, after))
                    for pr in problems:
                        log(f"warning: nftables: {pr}")
                    continue
                st = states[svc]
                ts = time.time() - origin
                if kind == "kill" and st and st["pid"] > 0:
                    os.kill(st["pid"], signal.SIGKILL)
                    log(f"t = {ts:.3f} s: {svc}: SIGKILL to its process (pid {st['pid']}; "
                        f"due at {t:.2f} s); its restart policy decides what follows")
                elif kind == "crash" and st and st["pid"] > 0:
                    # The schedule, not the policy, says when it comes back.
                    run(["docker", "update", "--restart", "no", ids[svc]], check=False)
                    os.kill(st["pid"], signal.SIGKILL)
                    if arg is None:
                        crashed_for_good.add(svc)
                    log(f"t = {ts:.3f} s: {svc}: crash by schedule, SIGKILL to its process (pid "
                        f"{st['pid']}; due at {t:.2f} s)"
                        + (f", restarted at {float(arg):.2f} s" if arg is not None else
                           ", not restarted"))
                elif kind == "restart":
                    run(["docker", "start", ids[svc]], check=False)
                    log(f"t = {ts:.3f} s: {svc}: restarted by schedule (due at {t:.2f} s)")
                    if kf:  # its new namespace gets the rules at once (bpe-entry waits for them)
                        states.update(container_states({svc: ids[svc]}))
                        attach_new(kf, states, origin)
                    run(["docker", "update", "--restart", "on-failure:3", ids[svc]], check=False)
                    polled = -1.0  # its new pid
                elif kind in ("pause", "unpause"):
                    run(["docker", kind, ids[svc]], check=False)
                    (paused.add if kind == "pause" else paused.discard)(svc)
                    log(f"t = {ts:.3f} s: docker {kind} {svc} (due at {t:.2f} s)")
            time.sleep(0.02 if pending else 0.5)
        for svc, c in loss_counters.items():
            if c:
                log(f"{svc}: its loss rules dropped {sum(c)} DDS packets (in {c[0]}, out {c[-1]}; "
                    "counted until its last look)")
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        for svc in paused:  # nothing left to pause for: let it finish
            run(["docker", "unpause", f"{project}_{svc}_1"], check=False)
        run(base + ["stop", "-t", "5"], check=False, env=env)
        if kf:
            tot = kf.counters()
            for nf in kf.faults:
                log(f"at the end: {kf.counters_line(nf, tot)} (every incarnation's namespace)")
            kf.close()
        if follower:
            follower.wait(timeout=10)
        ids = project_containers(project)
        final = container_states(ids)
        for svc, cid in ids.items():
            with open(os.path.join(results, "logs", f"{svc}.log"), "w", encoding="utf-8") as f:
                subprocess.run(["docker", "logs", cid], stdout=f, stderr=subprocess.STDOUT)
        if not a.keep:
            run(base + ["down", "-v", "--remove-orphans"], check=False, env=env)
    return report(final, states, results, services, crashed_for_good)


def report(final, states, results, services, crashed_for_good=()):
    ok = True
    lines = []
    for svc in services:
        st = final.get(svc) or states.get(svc)
        if st is None:
            ok = False
            lines.append(f"  {svc}: no container")
            continue
        # A container stopped by us (timeout) shows its SIGTERM/SIGKILL code.
        good = st["code"] == 0 and st["status"] == "exited"
        extra = ""
        if svc in crashed_for_good and st["code"] == 137:
            good, extra = True, ", crashed by schedule (not restarted)"
        ok = ok and good
        if st["restarts"]:
            extra += f", restarted {st['restarts']} time(s) by its restart policy"
        extra += ", out of memory" if st["oom"] else ""
        lines.append(f"  {svc}: exit code {st['code']}{extra}  (log "
                     f"{os.path.join(results, 'logs', svc + '.log')})")
    verdict = None
    try:
        with open(os.path.join(results, "network.json"), encoding="utf-8") as f:
            verdict = json.load(f)["verdict"]
    except (OSError, ValueError, KeyError):
        pass
    complete = verdict is not None and verdict.get("complete") is True
    if ok and complete:
        log(f"every process exited 0, run complete; rejected samples {verdict['rejected_text']}")
    else:
        why = []
        if verdict is None:
            why.append("the monitor wrote no verdict")
        else:
            why += verdict.get("incomplete", [])
        if not ok:
            why.append("a process did not exit 0")
        log("FAILED, run incomplete: " + "; ".join(why))
    for line in lines:
        print(line, flush=True)
    with open(os.path.join(results, "containers.json"), "w", encoding="utf-8") as f:
        json.dump({svc: final.get(svc) or states.get(svc) for svc in services}, f, indent=1)
    return 0 if ok and complete else 1


# ---- The command line --------------------------------------------------------------------------

DEFAULTS = {"mode": "lockstep", "discovery": "unicast", "domain": 7, "partition": "compose"}


def parse(argv):
    p = argparse.ArgumentParser(
        prog="./bpe compose", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="\n\n".join(__doc__.split("\n\n")[2:]))
    p.add_argument("scenario", help="scenario file (YAML)")
    p.add_argument("--out", help="where the compose file goes (default out/<name>-compose)")
    p.add_argument("--results", help="where the monitor writes its outputs (default --out)")
    p.add_argument("--mode", choices=["lockstep", "realtime"], default=DEFAULTS["mode"])
    p.add_argument("--discovery", choices=["unicast", "multicast"], default=DEFAULTS["discovery"],
                   help="unicast to every service by name on an internal bridge (default), or "
                        "SPDP multicast on a plain bridge")
    p.add_argument("--seed", type=int, help="random seed (overrides the scenario)")
    p.add_argument("--rate", type=float, help="sample rate in Hz (overrides the scenario)")
    p.add_argument("--noise", choices=["on", "off"], help="bearing noise (overrides the scenario)")
    p.add_argument("--duration", type=float, help="seconds (overrides the scenario)")
    p.add_argument("--domain", type=int, default=DEFAULTS["domain"], help="DDS domain id (0..230)")
    p.add_argument("--partition", default=DEFAULTS["partition"], help="DDS partition of the run")
    p.add_argument("--start-timeout", type=float,
                   help="seconds the world waits for every process (processes' default 30)")
    p.add_argument("--check", action="store_true",
                   help="compare with the files in --out instead of writing them")
    p.add_argument("--up", action="store_true", help="also run it, collect, tear down")
    p.add_argument("--timeout", type=float, help="--up: seconds before the run is stopped")
    p.add_argument("--keep", action="store_true", help="--up: leave the stopped containers")
    p.add_argument("--quiet", action="store_true", help="--up: no live line of the monitor")
    p.add_argument("--project", help="--up: the docker-compose project name (default bpe<pid>)")
    p.add_argument("--bin-dir", help="--up: the programs of the image (default build/release/bin)")
    p.add_argument("--loss", action="append", metavar="SERVICE=P",
                   help="--up, real time: nftables drops DDS packets of SERVICE with probability P")
    p.add_argument("--kill", action="append", metavar="SERVICE@T",
                   help="--up, real time: SIGKILL to SERVICE's process at scenario time T")
    p.add_argument("--faults", action="store_true",
                   help="--up, real time: the scenario's schedule on the containers (crash, pause; "
                        "loss, burst_loss, partition by nftables)")
    a = p.parse_args(argv)
    if not 0 <= a.domain <= 230:
        raise UsageError(f"--domain {a.domain}: not in 0..230")
    if not re.fullmatch(r"[A-Za-z0-9_.\-]+", a.partition):
        raise UsageError(f"--partition '{a.partition}': letters, digits, _ . - only")
    for spec in a.loss or []:
        m = re.fullmatch(r"([a-z0-9\-]+)=([0-9.]+)", spec)
        if not m or not 0 <= float(m.group(2)) <= 1:
            raise UsageError(f"--loss '{spec}': SERVICE=P with P in [0, 1] (e.g. agent-3=0.2)")
    for spec in a.kill or []:
        if not re.fullmatch(r"[a-z0-9\-]+@[0-9.]+", spec):
            raise UsageError(f"--kill '{spec}': SERVICE@SECONDS (e.g. agent-3@3)")
    for opt in ("rate", "duration", "start_timeout", "timeout"):
        v = getattr(a, opt)
        if v is not None and v <= 0:
            raise UsageError(f"--{opt.replace('_', '-')} {v}: must be positive")
    return a


def check_fault_options(a, n, leader):
    if (a.loss or a.kill or a.faults) and not a.up:
        raise UsageError("--loss, --kill and --faults act on a run: add --up")
    if a.mode != "realtime" and (a.loss or a.kill or a.faults):
        raise UsageError("--loss, --kill and --faults act on the wall clock: use --mode realtime "
                         "(lockstep emulates the fault schedule inside the processes)")
    services = [s for s, _, _ in services_of(n, leader)]
    for spec in (a.loss or []) + (a.kill or []):
        svc = re.split("[=@]", spec)[0]
        if svc not in services:
            raise UsageError(f"'{spec}': no service {svc} (services: {', '.join(services)})")


def main(argv):
    try:
        a = parse(argv)
        files, out_dir, results, name, n, leader = generate(a)
        check_fault_options(a, n, leader)
        if a.check:
            stale = []
            for path, text in files.items():
                try:
                    with open(path, encoding="utf-8") as f:
                        old = f.read()
                except OSError:
                    old = ""
                if old != text:
                    stale.append(path)
                    sys.stdout.writelines(difflib.unified_diff(
                        old.splitlines(True), text.splitlines(True), path, "generated"))
            if stale:
                print(f"bpe compose: out of date: {', '.join(stale)}; generate them again with "
                      f"the command in their first line", file=sys.stderr)
                return 1
            print(f"bpe compose: {', '.join(files)} up to date")
            return 0
        for path, text in files.items():
            os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        print(f"bpe compose: wrote {', '.join(files)} ({n + 2} services)")
        if a.up:
            return compose_up(a, out_dir, results, name, n, leader)
        return 0
    except UsageError as e:
        print(f"bpe compose: {e}", file=sys.stderr)
        return 2
    except RuntimeError as e:
        print(f"bpe compose: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
