<?xml version="1.0" encoding="UTF-8"?>
<!-- UDPv4 on every interface and no shared memory: a participant that talks to the others
     only over the network, as between two machines (bench/bench_split_hosts.py, whose two
     "hosts" are network namespaces of one machine, so they share /dev/shm). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>lab_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="lab_robots_udp_only" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>lab_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
