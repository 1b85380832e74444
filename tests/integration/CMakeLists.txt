# Integration tests: real processes over Cyclone DDS on loopback (label `integration`).
# Each test uses its own DDS domain id and a partition unique per run; every wait is bounded and
# every process started is stopped at the end (tests/integration/lib.sh). No timed assertions.

# Bus-level tests (conversion, partitions, liveliness) in one GoogleTest program.
bpe_add_test(NAME test_dds_bus SOURCES dds_bus_test.cpp LIBS bpe::dds LABELS integration)

# A participant that publishes malformed samples into a run.
# rogue.idl: the estimate topic without sequence bounds (its oversize attack).
idlc_generate(TARGET bpe_rogue_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/rogue.idl
              DEFAULT_EXTENSIBILITY final)
add_executable(bpe-rogue rogue.cpp)
target_link_libraries(bpe-rogue PRIVATE bpe::dds bpe_rogue_idl bpe::warnings)
target_include_directories(bpe-rogue SYSTEM PRIVATE ${CMAKE_CURRENT_BINARY_DIR})

# A participant that tries to read and write a secure run (DDS Security tests).
add_executable(bpe-secure-probe secure_probe.cpp)
target_link_libraries(bpe-secure-probe PRIVATE bpe::dds bpe::warnings)

set(_bpe_it_env "BPE_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "BPE_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
set(_bpe_it_programs bpe-sim bpe-launch bpe-world bpe-agent bpe-leader bpe-monitor bpe-rogue
                      bpe-secure-probe)

# bpe_add_script_test(NAME script DOMAIN d [TIMEOUT s]). A script that cannot run on the machine
# (no network namespaces, not root, a tool missing) exits 77 (lib.sh's `skip`): ctest reports it
# skipped, not passed.
function(bpe_add_script_test NAME SCRIPT DOMAIN TIMEOUT)
  add_test(NAME ${NAME} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/${SCRIPT} ${DOMAIN})
  set_tests_properties(${NAME} PROPERTIES LABELS integration TIMEOUT ${TIMEOUT}
                       ENVIRONMENT "${_bpe_it_env}" SKIP_RETURN_CODE 77)
endfunction()

bpe_add_script_test(distributed.lockstep_matches_sim lockstep_matches_sim.sh 31 120)
bpe_add_script_test(distributed.realtime_converges realtime_converges.sh 32 150)
bpe_add_script_test(distributed.lossy_link_converges lossy_converges.sh 33 150)
bpe_add_script_test(distributed.rogue_samples_rejected rogue_rejected.sh 34 150)
# Every attack class of a rogue participant at once (forged and absurd clocks, INT64_MAX ticks,
# absurd times, seq jumps, replays under fresh incarnations; the status flood: rogue_flood.sh).
bpe_add_script_test(distributed.rogue_attacks_rejected rogue_attacks.sh 41 240)
# 1e5 forged status ids written while a lockstep run goes: the run completes, rejects counted.
bpe_add_script_test(distributed.rogue_status_flood rogue_flood.sh 85 200)
bpe_add_script_test(distributed.loopback_only_namespace netns_loopback_only.sh 35 150)
bpe_add_script_test(distributed.killed_agent_reported killed_agent.sh 36 150)
bpe_add_script_test(distributed.lan_lossy_namespaces lan_lossy_namespaces.sh 37 240)
bpe_add_script_test(distributed.lockstep_faults_match_sim lockstep_faults_match_sim.sh 38 180)
# Real-time runs keep the wall clock: they run alone, not beside another test on the two cores.
set_tests_properties(distributed.realtime_converges distributed.killed_agent_reported
                     distributed.lan_lossy_namespaces PROPERTIES RUN_SERIAL TRUE)
# The fault schedule applied by bpe-launch in real time (crash, restart, pause), and on the netns
# substrate (partition by nftables in the switch; root, skips with 77 without namespaces or nft).
bpe_add_script_test(distributed.realtime_fault_schedule realtime_fault_schedule.sh 40 200)
bpe_add_script_test(distributed.netns_partition netns_partition.sh 39 200)
set_tests_properties(distributed.realtime_fault_schedule distributed.netns_partition
                     PROPERTIES RUN_SERIAL TRUE)

# DDS Security (bpe-launch --secure, deploy/security/): a secure run matches a plain one and
# bpe-sim; participants without valid credentials get nothing in or out; an agent's credentials
# cannot create the world's writers. Skip (77) without openssl or Cyclone's security plugins.
bpe_add_script_test(distributed.secure_converges secure_converges.sh 49 240)
bpe_add_script_test(distributed.secure_rogue_rejected secure_rogue_rejected.sh 50 240)
bpe_add_script_test(distributed.secure_agent_permissions secure_agent_permissions.sh 51 120)
set_tests_properties(distributed.secure_converges distributed.secure_rogue_rejected
                     distributed.secure_agent_permissions PROPERTIES SKIP_RETURN_CODE 77)

# Run fingerprint: a process of another run is refused (domain 45). Exit codes of incomplete
# runs (domain 46).
bpe_add_script_test(distributed.fingerprint_mismatch_refused fingerprint_refused.sh 45 150)
bpe_add_script_test(distributed.incomplete_run_exit_codes incomplete_run.sh 46 150)
# The start timeout bpe-launch gives every process: --start-timeout, or 30 s and 1 s more per
# process beyond 30 (domain 118; stand-in programs, no DDS traffic).
bpe_add_script_test(distributed.launch_start_timeout start_timeout.sh 118 60)
# A world that goes silent under way (stopped): the vehicles and the monitor end by themselves
# with exit code 1 (domain 100).
bpe_add_script_test(distributed.world_silent_vehicles_end world_silent.sh 100 150)

# The compose file of deploy/ is well-formed (no Docker engine is needed to check it).
find_program(BPE_DOCKER_COMPOSE docker-compose)
if(BPE_DOCKER_COMPOSE)
  add_test(NAME deploy.compose_file_valid
           COMMAND ${BPE_DOCKER_COMPOSE} -f ${PROJECT_SOURCE_DIR}/deploy/docker-compose.yml config -q)
  set_tests_properties(deploy.compose_file_valid PROPERTIES LABELS integration)
endif()

# `cmake --build ... --target bpe_integration_programs` builds what the scripts start.
add_custom_target(bpe_integration_programs DEPENDS ${_bpe_it_programs} test_dds_bus)

# bpe-suite on suites/smoke.yaml in sim mode (in process, no DDS): exit codes and reports.
add_test(NAME suite_smoke COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/suite_smoke.sh)
set_tests_properties(suite_smoke PROPERTIES LABELS suite TIMEOUT 120 ENVIRONMENT "${_bpe_it_env}")

# The programs' --version and the checks of the options that override scenario values (no DDS).
add_test(NAME cli.version_and_option_checks COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/command_line.sh)
set_tests_properties(cli.version_and_option_checks PROPERTIES LABELS cli TIMEOUT 60
                     ENVIRONMENT "${_bpe_it_env}")

# Recording (docs/recording.md): a lockstep run recorded by default and replayed bit for bit, bag
# info, compare, a truncated file (domain 65); a recorder killed with SIGKILL mid-run (domain 66).
bpe_add_script_test(distributed.record_replay_bit_for_bit record_replay.sh 65 150)
bpe_add_script_test(distributed.record_killed_leaves_valid_bag record_killed.sh 66 150)
# A real-time run over a lossy `lo` (its own network namespace, 5% of the datagrams dropped by
# nftables) replayed with the run's recorded timing reproduces the monitor's rows; the link
# model's replay does not (domain 108; root, skips with 77 without namespaces or nft). Alone.
bpe_add_script_test(distributed.realtime_replay_recorded_timing realtime_replay_timing.sh 108 150)
set_tests_properties(distributed.realtime_replay_recorded_timing PROPERTIES RUN_SERIAL TRUE)
add_dependencies(bpe_integration_programs bpe-record bpe-bag)
# The live dashboard in headless Chromium (skips with 77 without chromium); real time, alone.
bpe_add_script_test(distributed.dashboard_live dashboard_live.sh 70 120)
set_tests_properties(distributed.dashboard_live PROPERTIES RUN_SERIAL TRUE)
# Every asset of the dashboard's page is served by the monitor; formation.html loads nothing.
bpe_add_script_test(distributed.dashboard_assets_local dashboard_assets.sh 71 90)
