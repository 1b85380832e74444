# One service per process of a distributed run of scenarios/paper-closed-loop.yaml.
# Build context is the repository root. Validate: docker-compose -f deploy/docker-compose.yml config
# The services share the world's network namespace, so the loopback configuration applies as is.
version: "3.8"

x-bpe: &bpe
  image: bpe:latest
  environment: &bpe-env
    CYCLONEDDS_URI: file:///opt/bpe/cyclonedds/loopback.xml
    BPE_SCENARIO: scenarios/paper-closed-loop.yaml
    BPE_MODE: lockstep
    BPE_DOMAIN: "7"
    BPE_PARTITION: compose
  network_mode: "service:world"
  depends_on: [world]
  restart: "no"

services:
  world:
    image: bpe:latest
    build:
      context: ..
      dockerfile: deploy/Dockerfile
    environment: *bpe-env
    command: ["sh", "-c", "exec bpe-world $$BPE_SCENARIO --mode $$BPE_MODE --domain $$BPE_DOMAIN --partition $$BPE_PARTITION"]
    restart: "no"

  monitor:
    <<: *bpe
    volumes:
      - ../out/compose:/opt/bpe/out
    command: ["sh", "-c", "exec bpe-monitor $$BPE_SCENARIO --mode $$BPE_MODE --domain $$BPE_DOMAIN --partition $$BPE_PARTITION --out out"]

  leader:
    <<: *bpe
    command: ["sh", "-c", "exec bpe-leader $$BPE_SCENARIO --mode $$BPE_MODE --domain $$BPE_DOMAIN --partition $$BPE_PARTITION --id 1"]

  agent2:
    <<: *bpe
    command: ["sh", "-c", "exec bpe-agent $$BPE_SCENARIO --mode $$BPE_MODE --domain $$BPE_DOMAIN --partition $$BPE_PARTITION --id 2"]

  agent3:
    <<: *bpe
    command: ["sh", "-c", "exec bpe-agent $$BPE_SCENARIO --mode $$BPE_MODE --domain $$BPE_DOMAIN --partition $$BPE_PARTITION --id 3"]

  agent4:
    <<: *bpe
    command: ["sh", "-c", "exec bpe-agent $$BPE_SCENARIO --mode $$BPE_MODE --domain $$BPE_DOMAIN --partition $$BPE_PARTITION --id 4"]
