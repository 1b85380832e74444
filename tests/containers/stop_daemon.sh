#!/usr/bin/env bash
# Cleanup fixture of the container tests: the Docker daemon that containers.runtime_image started
# (if it did) is stopped again; a daemon that was already running is left alone. The images stay
# on disk, for the next run.
source "$(dirname "$0")/lib.sh"
bash "$SRC/deploy/images.sh" stop-daemon "$BIN/../containers-dockerd.pid" || fail "the daemon did not stop"
echo OK
