<?xml version="1.0" encoding="UTF-8"?>
<!--
  The buoy stack's default DDS network surface (BUOY_DDS=loopback): Fast DDS 2.14 listens
  and sends on 127.0.0.1 and shared memory only, so no other host can discover or command
  the vehicle. Loaded through FASTRTPS_DEFAULT_PROFILES_FILE, which buoy_runtime.dds sets
  for every process of the stack. See docs/network.md.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>buoy_shared_memory</transport_id>
        <type>SHM</type>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>buoy_loopback_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <!-- unicast discovery reaches participants 0..31 on this host (one per process) -->
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="buoy_loopback" is_default_profile="true">
      <rtps>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>buoy_shared_memory</transport_id>
          <transport_id>buoy_loopback_udp</transport_id>
        </userTransports>
        <builtin>
          <!-- discovery: unicast on loopback only, no multicast listener or announcement -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
        </defaultUnicastLocatorList>
      </rtps>
    </participant>
  </profiles>
</dds>
