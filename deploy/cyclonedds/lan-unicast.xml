<?xml version="1.0" encoding="UTF-8" ?>
<!--
  bpe on a LAN without multicast (Wi-Fi, cloud, switched networks that filter it): discovery
  by unicast to a fixed list of peers, one Peer per machine of the run; a machine that runs more
  than one bpe process must list its own address too, or its processes do not find each other. Edit the addresses, or use BPE_DDS_PEER1..4 from the environment. Each machine
  probes participant indices 0..MaxAutoParticipantIndex on every peer, so keep the index limit
  above the number of bpe processes on the busiest machine.
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${BPE_DDS_INTERFACE:-eth0}" />
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="${BPE_DDS_PEER1:-192.168.1.10}" />
        <Peer address="${BPE_DDS_PEER2:-192.168.1.11}" />
        <Peer address="${BPE_DDS_PEER3:-192.168.1.12}" />
        <Peer address="${BPE_DDS_PEER4:-192.168.1.13}" />
      </Peers>
      <LeaseDuration>3s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
