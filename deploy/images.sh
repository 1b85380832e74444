#!/usr/bin/env bash
# The Docker side of ./bpe compose --up and tests/containers:
#   deploy/images.sh daemon         the daemon answers, or is started (root, dockerd installed:
#                                   `dockerd $BPE_DOCKERD_ARGS`, log ${TMPDIR:-/tmp}/bpe-dockerd.log;
#                                   it picks overlay2 where the kernel and the file system allow,
#                                   vfs otherwise: BPE_DOCKERD_ARGS=--storage-driver=vfs forces
#                                   it); exit 77 if it cannot
#   deploy/images.sh base           the image debian:12: present, pulled, or made here with
#                                   debootstrap (minbase, from the host's Debian mirror) and
#                                   imported; kept in the daemon, made once
#   deploy/images.sh runtime BIN    bpe-runtime:latest (or $BPE_RUNTIME_IMAGE): debian:12, the
#                                   runtime libraries, and the programs of BIN (bpe-world, -agent,
#                                   -leader, -monitor)
#   deploy/images.sh stop-daemon F  stops the daemon `daemon` started if it wrote its pid into F
#                                   (BPE_DOCKERD_PIDFILE=F): the tests' cleanup
# Each step does the ones before it. Exit 77: containers cannot run on this machine (no docker,
# a daemon that cannot be reached or started); other non-zero: a step failed.
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# The tests of each build tree set their own tag (tests/containers/CMakeLists.txt), so that two
# trees testing at once never run each other's programs.
RUNTIME_IMAGE=${BPE_RUNTIME_IMAGE:-bpe-runtime:latest}
PROGRAMS=(bpe-world bpe-agent bpe-leader bpe-monitor)

say() { printf 'bpe images: %s\n' "$*" >&2; }

# Many steps of several processes (two tests, a user) would collide: one at a time.
lock() {
  exec 9>"${TMPDIR:-/tmp}/bpe-images.lock"
  flock 9
}

daemon() {
  command -v docker >/dev/null || { say "no docker client (apt-get install docker.io)"; exit 77; }
  docker info >/dev/null 2>&1 && return 0
  if ! command -v dockerd >/dev/null || [ "$(id -u)" -ne 0 ]; then
    say "the Docker daemon does not answer, and it cannot be started here (needs root and" \
        "dockerd: apt-get install docker.io)"
    exit 77
  fi
  local logf="${TMPDIR:-/tmp}/bpe-dockerd.log"
  # shellcheck disable=SC2086 # word splitting of the daemon's arguments is intended
  say "starting the Docker daemon: dockerd ${BPE_DOCKERD_ARGS:-} (log $logf)"
  # shellcheck disable=SC2086
  setsid dockerd ${BPE_DOCKERD_ARGS:-} >"$logf" 2>&1 </dev/null &
  local pid=$!
  for _ in $(seq 1 150); do
    if docker info >/dev/null 2>&1; then
      say "daemon up (pid $pid)"
      # Who started it may want to stop it again (the tests' cleanup fixture).
      [ -n "${BPE_DOCKERD_PIDFILE:-}" ] && echo "$pid" >"$BPE_DOCKERD_PIDFILE"
      return 0
    fi
    sleep 0.2
  done
  say "the Docker daemon did not come up within 30 s; its log:"
  tail -20 "$logf" >&2
  exit 77
}

# The host's Debian mirror, as apt has it (deb822 sources or sources.list), or $BPE_DEBIAN_MIRROR.
debian_mirror() {
  if [ -n "${BPE_DEBIAN_MIRROR:-}" ]; then echo "$BPE_DEBIAN_MIRROR"; return; fi
  local m
  m=$(sed -n 's/^URIs:[[:space:]]*\([^[:space:]]*\/debian\)\/\{0,1\}$/\1/p' \
        /etc/apt/sources.list.d/*.sources 2>/dev/null | head -1)
  [ -n "$m" ] || m=$(sed -n 's/^deb[[:space:]]\{1,\}\(\[[^]]*\][[:space:]]\{1,\}\)\{0,1\}\([^[:space:]]*\/debian\)\/\{0,1\}[[:space:]].*/\2/p' \
                       /etc/apt/sources.list 2>/dev/null | head -1)
  echo "$m"
}

base() {
  daemon
  docker image inspect debian:12 >/dev/null 2>&1 && return 0
  lock
  docker image inspect debian:12 >/dev/null 2>&1 && return 0
  say "no image debian:12: trying to pull it"
  if timeout 60 docker pull -q debian:12 >/dev/null 2>&1; then return 0; fi
  command -v debootstrap >/dev/null || { say "cannot pull debian:12 and no debootstrap" \
    "(apt-get install debootstrap)"; exit 1; }
  local mirror root t
  mirror=$(debian_mirror)
  [ -n "$mirror" ] || { say "no Debian mirror in /etc/apt/sources.list*: set BPE_DEBIAN_MIRROR"; exit 1; }
  root=$(mktemp -d "${TMPDIR:-/tmp}/bpe-debian12.XXXXXX")
  t=$(date +%s)
  say "making debian:12 with debootstrap (minbase, bookworm, $mirror; a few minutes, once)"
  if ! debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.log" 2>&1; then
    tail -20 "$root.log" >&2; rm -rf "$root"; say "debootstrap failed (log $root.log)"; exit 1
  fi
  rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/lib/apt/lists/*
  tar -C "$root" -c . | docker import \
    --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
    --change 'CMD ["bash"]' - debian:12 >/dev/null
  rm -rf "$root" "$root.log"
  say "debian:12 made and imported in $(($(date +%s) - t)) s"
}

runtime() {
  local bin=${1:?usage: images.sh runtime BIN_DIR}
  for p in "${PROGRAMS[@]}"; do
    [ -x "$bin/$p" ] || { say "$bin/$p is missing (build it: ./bpe build)"; exit 1; }
  done
  base
  lock
  # The context: only what the image holds (a few MB), not the repository.
  local ctx t
  ctx=$(mktemp -d "${TMPDIR:-/tmp}/bpe-runtime-ctx.XXXXXX")
  mkdir -p "$ctx/bin"
  for p in "${PROGRAMS[@]}"; do cp "$bin/$p" "$ctx/bin/"; done
  cp "$HERE/container-entry.sh" "$ctx/bpe-entry"
  cp -r "$HERE/cyclonedds" "$ctx/cyclonedds"
  cp -r "$HERE/../scenarios" "$ctx/scenarios"
  t=$(date +%s)
  if ! docker build -q -t "$RUNTIME_IMAGE" -f "$HERE/runtime.Dockerfile" "$ctx" >"$ctx.log" 2>&1; then
    cat "$ctx.log" >&2; rm -rf "$ctx" "$ctx.log"; say "docker build of $RUNTIME_IMAGE failed"; exit 1
  fi
  rm -rf "$ctx" "$ctx.log"
  say "$RUNTIME_IMAGE built in $(($(date +%s) - t)) s"
}

# stop-daemon PIDFILE: stops the daemon that `daemon` started and wrote into PIDFILE (and only
# that one), at most 30 s; the images stay on disk for its next start.
stop_daemon() {
  local f=${1:?usage: images.sh stop-daemon PIDFILE} pid
  [ -f "$f" ] || return 0
  pid=$(cat "$f")
  rm -f "$f"
  [ -n "$pid" ] && [ "$(cat /proc/"$pid"/comm 2>/dev/null)" = dockerd ] || return 0
  say "stopping the Docker daemon started for the tests (pid $pid)"
  kill -TERM "$pid"
  for _ in $(seq 1 150); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.2; done
  say "the daemon (pid $pid) is still running after 30 s"
  return 1
}

case "${1:-}" in
  daemon) daemon ;;
  stop-daemon) shift; stop_daemon "$@" ;;
  base) base ;;
  runtime) shift; runtime "$@" ;;
  *) say "usage: images.sh daemon | base | runtime BIN_DIR | stop-daemon PIDFILE"; exit 2 ;;
esac
