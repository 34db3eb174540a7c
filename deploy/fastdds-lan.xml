<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Colocate deployment profile for a workbench LAN (Fast DDS 2.9). This OPENS THE NETWORK:
  UDPv4 on the listed interface plus shared memory between local processes, discovery by
  multicast on that interface. Never used by tests or the demo (they stay on loopback).

  Use: colocate-server with the option profiles (two dashes) set to this file, or
       FASTRTPS_DEFAULT_PROFILES_FILE=/path/to/fastdds-lan.xml for every Colocate process.

  Adapt before use:
   - interfaceWhiteList: the workbench LAN address of this host (192.168.10.20 is a placeholder;
     a Colocate program refuses to start when no interface of the host has a listed address).
     Remove the whitelist to use every interface (not recommended).
   - On networks without multicast, list the server host under initialPeersList.
   - DDS-Security is required with this profile: every Colocate program refuses to start with it
     unless given --security DIR/NAME (an identity made by deploy/pki.sh; the option adds the
     dds.sec.* properties) or --insecure (then it warns on every start).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>colocate_udp_lan</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>192.168.10.20</address>
        </interfaceWhiteList>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>colocate_shm</transport_id>
        <type>SHM</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="colocate_lan" is_default_profile="true">
      <rtps>
        <name>colocate_lan</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports>
          <transport_id>colocate_udp_lan</transport_id>
          <transport_id>colocate_shm</transport_id>
        </userTransports>
        <builtin>
          <!-- Multicast discovery on the whitelisted interface (Fast DDS's default group). -->
          <metatrafficMulticastLocatorList>
            <locator>
              <udpv4>
                <address>239.255.0.1</address>
              </udpv4>
            </locator>
          </metatrafficMulticastLocatorList>
          <!-- Discovery also needs a unicast locator: DDS-Security's authentication handshake
               is sent by unicast, and without this list a participant whose multicast list is
               set announces none (insecure discovery still works, secure never completes).
               0.0.0.0 stands for the whitelisted interface. -->
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>0.0.0.0</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <!-- Without multicast: the server host here.
          <initialPeersList>
            <locator><udpv4><address>192.168.10.10</address></udpv4></locator>
          </initialPeersList>
          -->
          <discovery_config>
            <initialAnnouncements>
              <count>10</count>
              <period>
                <nanosec>50000000</nanosec>
              </period>
            </initialAnnouncements>
            <leaseDuration>
              <sec>10</sec>
            </leaseDuration>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
