<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for the lab: every robot's computer and the operator's laptop on one Wi-Fi
     network, unicast discovery to a fixed peer list (Wi-Fi multicast is unreliable and floods
     the access point). Edit the addresses to your robots' (static DHCP leases), keep the same
     file on every machine, and set on each:
       export RMW_IMPLEMENTATION=rmw_cyclonedds_cpp
       export CYCLONEDDS_URI=file:///path/to/hardware/dds/cyclonedds_lab.xml
       export ROS_DOMAIN_ID=14        (the fleet file's network.domain_id)
     NetworkInterface autodetermine picks the Wi-Fi interface; name it (e.g. wlan0) on a robot
     with several. Large camera images: keep them on the robot (the agent runs there); only
     tokens, e-stop and small messages cross the Wi-Fi. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface autodetermine="true" priority="default" multicast="false"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>40</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="192.168.1.101"/>  <!-- locobot1 -->
        <Peer address="192.168.1.102"/>  <!-- locobot2 -->
        <Peer address="192.168.1.103"/>  <!-- locobot3 -->
        <Peer address="192.168.1.104"/>  <!-- locobot4 -->
        <Peer address="192.168.1.100"/>  <!-- operator laptop (e-stop, monitoring) -->
        <Peer address="127.0.0.1"/>      <!-- this machine's own driver and agent -->
      </Peers>
    </Discovery>
    <Internal>
      <Watermarks>
        <WhcHigh>500kB</WhcHigh>
      </Watermarks>
    </Internal>
  </Domain>
</CycloneDDS>
