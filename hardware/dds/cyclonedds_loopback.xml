<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS on one machine: loopback only, no multicast, unicast discovery to 127.0.0.1.
     The twin server, the agents and any ROS 2 node started with
     CYCLONEDDS_URI=file://$PWD/hardware/dds/cyclonedds_loopback.xml find each other here.
     The domain id is chosen by the process (ROS_DOMAIN_ID / the fleet file), hence Id="any". -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
