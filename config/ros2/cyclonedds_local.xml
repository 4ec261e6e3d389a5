<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS (rmw_cyclonedds) on the same host as a site of the `local` profile:
     UDP on 127.0.0.1 only, no multicast, unicast discovery to the well-known ports of
     participant indices 0..31 (those Fast DDS takes for the product's participants).
     CYCLONEDDS_URI=file://$PWD/config/ros2/cyclonedds_local.xml -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>
      <Peers><Peer address="127.0.0.1"/></Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
