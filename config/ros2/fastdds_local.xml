<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS profile for a ROS 2 tool (rviz2, ros2 topic, a lidar driver) on the same host as
  amr-traffic-server / amrd with their default `comm.transport: local` (docs/ros2.md):

    export ROS_DOMAIN_ID=<comm.domain_id>
    export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
    export FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/config/ros2/fastdds_local.xml

  It is our `local` profile (comm/src/participant.cpp) written as XML:
  - shared memory (24 MiB segments) and UDPv4 on 127.0.0.1 only, no built-in transports;
  - discovery by unicast only: metatraffic on 127.0.0.1 at the well-known port of the
    participant id (port left out = 0 = that port), initial peers 127.0.0.1 for participant
    ids 0..31 (maxInitialPeersRange 32, as ours; Fast DDS's default of 4 would miss a site with
    more than four participants on this host), no multicast at all (a unicast metatraffic list
    with no multicast list);
  - a 3 s participant lease announced every 0.5 s, so a vanished participant is noticed as fast
    as the stack notices one;
  - user data locators left to Fast DDS: 127.0.0.1 at the participant's well-known user port,
    and its default shared-memory port (ours take a port of their own: shm_unicast.hpp).
  A participant whose lists differ (multicast only, another interface) never meets ours.
  test_integration_ros2_face loads this file and talks to a running server and amrd through it.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>amr_local_shm</transport_id>
        <type>SHM</type>
        <segment_size>25165824</segment_size>
        <maxMessageSize>12582912</maxMessageSize>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>amr_local_udp</transport_id>
        <type>UDPv4</type>
        <!-- Large grids are fragmented: big socket buffers keep a burst from being dropped. -->
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>32</maxInitialPeersRange>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="amr_local" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>amr_local_shm</transport_id>
          <transport_id>amr_local_udp</transport_id>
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
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
