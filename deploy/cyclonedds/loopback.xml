<?xml version="1.0" encoding="UTF-8" ?>
<!--
  bpe: every process of a run on one machine, over the loopback interface only.
  No multicast: discovery is unicast to 127.0.0.1, probing the ports of participant indices
  0..MaxAutoParticipantIndex, so the index limit must exceed the number of processes of a run
  (world + monitor + one per agent, plus ddsperf or a test program). 79: a run of 64 agents (66
  participants) with room for test programs, up to 78 agents. Every index is a probe target of
  every participant at its creation (and each SPDP interval), so a higher limit costs start-up
  time (participant creation, measured under load 15: 14-45 ms at 60, 82-166 ms at 119). The
  hard ceiling is 119, from the default port mapping: participant i of domain d listens on
  7400 + 250 d + 10 + 2 i (and + 1), which must stay below the next domain's 7400 + 250 (d + 1).
  Used by default by bpe-launch, the integration tests and bench/distributed.sh.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>79</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1" />
      </Peers>
      <!-- A killed process is considered gone after this much silence. -->
      <LeaseDuration>3s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
