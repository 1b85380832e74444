# Container tests (label `containers`): the deployments of ./bpe compose run for real, one
# container per process on the run's own bridge network (deploy/compose.py, deploy/README.md).
# Each skips (exit 77) where containers cannot run: no docker, or a daemon that neither answers
# nor can be started. The fixture containers.runtime_image starts the daemon if needed and makes
# the images (debian:12 once, by debootstrap when it cannot be pulled; bpe-runtime:latest from
# the programs just built, seconds when cached). Domains 60-64, 112 and 113.
# The runtime image's tag is this build tree's own (a hash of its path): two trees testing at
# once (a user's and a CI clone's) never run each other's programs under bpe-runtime:latest.
string(MD5 _bpe_tree_hash "${CMAKE_BINARY_DIR}")
string(SUBSTRING "${_bpe_tree_hash}" 0 12 _bpe_tree_hash)
set(_bpe_ct_env "BPE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "BPE_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    "BPE_RUNTIME_IMAGE=bpe-runtime:tree-${_bpe_tree_hash}")

function(bpe_add_container_test NAME SCRIPT DOMAIN TIMEOUT)
  add_test(NAME ${NAME} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${SCRIPT} ${DOMAIN})
  set_tests_properties(${NAME} PROPERTIES LABELS containers TIMEOUT ${TIMEOUT}
                       ENVIRONMENT "${_bpe_ct_env}" SKIP_RETURN_CODE 77
                       FIXTURES_REQUIRED bpe_runtime_image RUN_SERIAL TRUE)
endfunction()

# The generator alone (no Docker): deploy/docker-compose.yml in sync, services, --faults, bad input.
add_test(NAME containers.generator COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/generator.sh)
set_tests_properties(containers.generator PROPERTIES LABELS unit-deploy TIMEOUT 60
                     ENVIRONMENT "${_bpe_ct_env}" SKIP_RETURN_CODE 77)

add_test(NAME containers.runtime_image COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/runtime_image.sh)
# debootstrap of debian:12 on first use: minutes on a loaded machine.
set_tests_properties(containers.runtime_image PROPERTIES LABELS containers TIMEOUT 900
                     ENVIRONMENT "${_bpe_ct_env}" SKIP_RETURN_CODE 77
                     FIXTURES_SETUP bpe_runtime_image RUN_SERIAL TRUE)

# Real time keeps the wall clock: every container test runs alone (RUN_SERIAL).
bpe_add_container_test(containers.lockstep_matches_sim lockstep_matches_sim.sh 60 240)
bpe_add_container_test(containers.realtime_converges realtime_converges.sh 61 240)
bpe_add_container_test(containers.killed_vehicle_restarts killed_vehicle_restarts.sh 62 240)
bpe_add_container_test(containers.lossy_container lossy_container.sh 63 240)
bpe_add_container_test(containers.scheduled_partition scheduled_partition.sh 112 240)
bpe_add_container_test(containers.ring10_completes ring10_completes.sh 113 360)


add_test(NAME containers.stop_daemon COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stop_daemon.sh)
set_tests_properties(containers.stop_daemon PROPERTIES LABELS containers TIMEOUT 60
                     ENVIRONMENT "${_bpe_ct_env}" FIXTURES_CLEANUP bpe_runtime_image RUN_SERIAL TRUE)

# Vehicles whose run never starts leave after --start-timeout + 10 s (loopback, no Docker).
add_test(NAME containers.vehicle_start_timeout COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/vehicle_start_timeout.sh 64)
set_tests_properties(containers.vehicle_start_timeout PROPERTIES LABELS integration TIMEOUT 90
                     ENVIRONMENT "${_bpe_ct_env}")
