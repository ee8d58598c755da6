<?xml version="1.0" encoding="UTF-8"?>
<!-- Keep every DDS socket of the graph on loopback: UDPv4 restricted to 127.0.0.1 plus shared memory,
     builtin transports off, discovery through the initial peer 127.0.0.1 (docs/design.md).
     The default unicast locator below names the UDP address alone, so user data goes over UDP loopback,
     not shared memory (measured: 5000 Imu messages between two processes took about 5200 datagrams; with
     that locator removed, about 100, all discovery). Removing it made nominal as processes neither
     clearly faster nor slower (43.4 and 52.4 s against 51.2 and 47.8 s, alternating), so it stays: the
     buffers below are what keeps a loaded machine from dropping a fleet's best-effort streams.
     The UDP sockets' buffers hold several seconds of a fleet's sensor streams (best effort), which the
     simulator may send up to the recorder's lock-step window ahead of a process the machine has not yet
     scheduled: the kernel's default (about 208 kB) overflowed on a loaded machine and lost some. The
     kernel caps them at net.core.rmem_max / wmem_max. A two-host run's profiles take them from here.
     The initial peer 127.0.0.1 names no port, so Fast DDS sends discovery to the ports of the first
     maxInitialPeersRange participants of the domain on this machine (its default, 4): with two ROS tools
     already open (ros2 topic echo, a bridge), the cloud and the estimator took slots 4 and 5 (counted from 0)
     and never found each other. 64 slots hold a ten-vehicle fleet's processes and a desk of tools (a
     domain's ports have room for about 120 participants). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>loopback_udp</transport_id>
      <type>UDPv4</type>
      <maxInitialPeersRange>64</maxInitialPeersRange>
      <sendBufferSize>4194304</sendBufferSize>
      <receiveBufferSize>4194304</receiveBufferSize>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="loopback_only" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>shm</transport_id>
        <transport_id>loopback_udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
      <builtin>
        <initialPeersList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </initialPeersList>
        <metatrafficUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </metatrafficUnicastLocatorList>
      </builtin>
      <defaultUnicastLocatorList>
        <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
      </defaultUnicastLocatorList>
    </rtps>
  </participant>
</profiles>
