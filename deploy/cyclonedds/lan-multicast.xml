<?xml version="1.0" encoding="UTF-8" ?>
<!--
  bpe on a LAN with working multicast: one process per machine (or several), discovery by
  SPDP multicast on the named interface. Replace eth0 by the interface of the vehicle network
  (`ip -br addr`), or set it at run time without editing this file:
    CYCLONEDDS_URI="file://$PWD/deploy/cyclonedds/lan-multicast.xml" BPE_DDS_INTERFACE=eth0
  (the ${BPE_DDS_INTERFACE:-eth0} below is expanded by Cyclone DDS from the environment).
-->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="${BPE_DDS_INTERFACE:-eth0}" multicast="true" />
      </Interfaces>
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <LeaseDuration>3s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
