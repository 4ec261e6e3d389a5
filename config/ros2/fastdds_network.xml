<?xml version="1.0" encoding="UTF-8"?>
<!--
  TEMPLATE: Fast DDS profile for a ROS 2 machine on the site network (rviz2 on an operator's
  laptop, a lidar driver on a robot's sensor computer) talking to amr-traffic-server / amrd
  running with `comm.transport: network` (docs/ros2.md, docs/deployment.md). Copy it, then edit
  the lines marked CHANGE:

    export ROS_DOMAIN_ID=<comm.domain_id>
    export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
    export FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/your/fastdds_network.xml

  It is our `network` profile (comm/src/participant.cpp) written as XML: UDPv4 on the named
  interface only (plus shared memory for participants on the same machine), datagrams of at
  most 1400 bytes (one Ethernet frame: a large map is cut into RTPS fragments repaired one by
  one instead of whole 64 KB datagrams lost to one lost IP fragment), multicast discovery on the
  interface, a 3 s participant lease announced every 0.5 s.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>amr_site_shm</transport_id>
        <type>SHM</type>
        <segment_size>25165824</segment_size>
        <maxMessageSize>12582912</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>amr_site_udp</transport_id>
        <type>UDPv4</type>
        <maxMessageSize>1400</maxMessageSize>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <!-- CHANGE: this machine's interface on the site network (`ip -4 addr`), by name
               as comm.interfaces names it on the robots and the server, or by its IPv4
               address. Fast DDS 2.9's XML knows only <address> here (no <interface> element:
               it refuses the whole file), and matches the text against interface names and
               addresses alike. One <address> per interface. -->
          <address>eth0</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="amr_site" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>amr_site_shm</transport_id>
          <transport_id>amr_site_udp</transport_id>
        </userTransports>
        <builtin>
          <discovery_config>
            <leaseDuration>
              <sec>3</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>0</sec>
              <nanosec>500000000</nanosec>
            </leaseAnnouncement>
          </discovery_config>
          <!-- CHANGE (only where multicast does not cross the site's switches / Wi-Fi): give
               the server's and the robots' addresses as initial peers, one locator each:
          <initialPeersList>
            <locator><udpv4><address>192.168.10.2</address></udpv4></locator>
          </initialPeersList>
          -->
          <!-- CHANGE (only with comm.discovery_server set): discover through that server
               instead of multicast. ROS 2 tools take it from ROS_DISCOVERY_SERVER=IP:PORT too.
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>192.168.10.2</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
          </discovery_config>
          -->
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
