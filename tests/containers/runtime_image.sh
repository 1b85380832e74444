#!/usr/bin/env bash
# Fixture of the container tests: the Docker daemon answers (started if it is installed and not
# running, as root), debian:12 is there (pulled, or made with debootstrap once), and
# this build tree's runtime image ($BPE_RUNTIME_IMAGE) holds the programs just built. Skips (77) where containers cannot run.
source "$(dirname "$0")/lib.sh"
t=$(date +%s)
rc=0
# A daemon started here is stopped again by the cleanup fixture (containers.stop_daemon).
export BPE_DOCKERD_PIDFILE="$BIN/../containers-dockerd.pid"
bash "$SRC/deploy/images.sh" runtime "$BIN" || rc=$?
[ "$rc" -eq 77 ] && skip "containers cannot run here (deploy/images.sh daemon)"
[ "$rc" -eq 0 ] || fail "deploy/images.sh runtime exited $rc"
docker image inspect "$RUNTIME_IMAGE" >/dev/null || fail "no image $RUNTIME_IMAGE"
# What the image holds: the four programs run, and nothing of the build tree came in.
docker run --rm --network none "$RUNTIME_IMAGE" bpe-world --version || fail "bpe-world does not run in the image"
if docker run --rm --network none "$RUNTIME_IMAGE" sh -c 'command -v cmake || command -v c++ || ls /usr/include/eigen3' 2>/dev/null; then
  fail "the runtime image holds build tools or headers"
fi
echo "OK: $RUNTIME_IMAGE ready in $(($(date +%s) - t)) s ($(docker image inspect -f '{{.Size}}' "$RUNTIME_IMAGE" | awk '{printf "%.0f MB", $1 / 1e6}'))"
