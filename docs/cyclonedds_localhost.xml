<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Cyclone DDS configuration to read ScanTwin's topics on this machine (docs/cyclonedds.md):
      export CYCLONEDDS_URI=file://$PWD/docs/cyclonedds_localhost.xml
  ScanTwin's processes speak UDPv4 on 127.0.0.1 only, without multicast (idl/scantwin_dds_profiles.xml):
  Cyclone must do the same, and find them by unicast discovery (SPDP sent to the peer 127.0.0.1 on the
  ports of participant indices 0..MaxAutoParticipantIndex, the RTPS port mapping both stacks use).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <!-- ScanTwin's error chunks are ~48 KB: the default 64 KB UDP payload limit is fine -->
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <!-- Fast DDS's initial peers cover participant ids 0..31 (maxInitialPeersRange 32): stay inside -->
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
