<?xml version="1.0" encoding="UTF-8"?>
<!-- The transports of a lab_robots node when nothing opens it to other hosts
     (nodekit.transport): shared memory, and UDPv4 on the loopback interface only. Fast DDS
     otherwise binds its UDP ports on every interface and answers any unicast discovery
     message, whatever ROS_AUTOMATIC_DISCOVERY_RANGE says. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>lab_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>lab_udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="lab_robots_this_host_only" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>lab_shm</transport_id>
          <transport_id>lab_udp_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
