# Shared by the container tests: tests/integration/lib.sh (paths, $WORK, bounded waits, fail,
# skip, final_metric), plus `need_containers` (skips, exit 77, where containers cannot run),
# `sim_reference NAME SCENARIO OPTS...` (bpe-sim's run that a deployment is compared with) and
# `compose_up NAME TIMEOUT ARGS...` (./bpe compose ARGS --up in the background, waited for; its
# exit code in $BG_RC, its output in $WORK/NAME.out).
source "$(dirname "${BASH_SOURCE[0]}")/../integration/lib.sh"
COMPOSE="$SRC/deploy/compose.py"
# This build tree's runtime image (set by tests/containers/CMakeLists.txt; images.sh and
# compose.py read the same variable).
RUNTIME_IMAGE=${BPE_RUNTIME_IMAGE:-bpe-runtime:latest}

# need_containers: docker, docker-compose and a daemon that answers (started by the fixture
# containers.runtime_image if it was not running); else the test is skipped.
need_containers() {
  command -v docker >/dev/null || skip "no docker client"
  command -v docker-compose >/dev/null || skip "no docker-compose"
  docker info >/dev/null 2>&1 || skip "the Docker daemon does not answer"
  docker image inspect "$RUNTIME_IMAGE" >/dev/null 2>&1 || skip "no image $RUNTIME_IMAGE"
}

# sim_reference NAME SCENARIO OPTS...: bpe-sim's sampled run of SCENARIO with OPTS into
# $WORK/NAME (its output in $WORK/NAME.out), the reference of a container run; fails the test if
# bpe-sim fails.
sim_reference() {
  local name=$1 scen=$2; shift 2
  "$BIN/bpe-sim" "$scen" --time-model sampled "$@" --quiet --out "$WORK/$name" \
    >"$WORK/$name.out" 2>&1 || { cat "$WORK/$name.out"; fail "bpe-sim failed"; }
}

# compose_up NAME TIMEOUT ARGS...: the project name is the test's and NAME, so that what an
# interrupted run left is removed by the next one (compose.py removes its project's leftovers).
compose_up() {
  local name=$1 timeout=$2; shift 2
  local project="bpetest${TEST_NAME//[^a-z0-9]/}${name//[^a-z0-9]/}"
  start_bg "$name" python3 "$COMPOSE" "$@" --up --quiet --project "$project" \
    --bin-dir "$BIN" --timeout "$timeout"
  wait_bg "$name" $((timeout + 60))
}

# Real time in containers on a loaded 2-core machine: the figures of a run, for the log.
show_run() {
  tail -n 12 "$WORK/$1.out"
}
