<?xml version="1.0" encoding="UTF-8" ?>
<!--
  The ScanTwin discovery server (Fast DDS 2.9 XML), for Debian's fast-discovery-server (fastdds-tools)
  with DDS-Security, next to idl/scantwin_dds_profiles_discovery_server.xml (its clients):

    cd PKI && fast-discovery-server -i 0 -l ADDRESS -p 11811 \
                 -x scantwin_discovery_server_0@.../idl/scantwin_discovery_server.xml

  PKI is the run's folder of `twin security init PKI` with the server's own identity added
  (PKI/discovery_server/cert.pem, key.pem, signed by PKI/ca.pem, and its grant in the signed
  permissions document: docs/deploy-multihost.md, tests/system/multihost_run.sh). The security files
  below are relative file: URIs, resolved against the server's working directory, so one file serves
  every PKI folder. The server id, address and port are the command line's (-i, -l, -p override this
  file, but not the GUID prefix: each profile states its server's); server 1 is the same with -i 1
  and profile scantwin_discovery_server_1 on its own host.

  The server only relays discovery: it creates no DataWriter or DataReader, so its grant allows
  the domains and no topic. Transports: UDPv4 only, no multicast (a SERVER has no multicast
  metatraffic), Fast DDS's built-in transports off.
  Without DDS-Security (the processes' insecure opt-out) start the server without -x.
  Fast DDS 2.9 (Debian 12) cannot do discovery through a secure server: with this file the server
  runs, but its GUID prefix is rewritten by PKI-DH and the security manager refuses its endpoints
  (measured; docs/deploy-multihost.md). The file is for Fast DDS >= 2.10, untested here.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>scantwin_udp_hosts</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="scantwin_discovery_server_0">
      <rtps>
        <name>scantwin discovery server 0</name>
        <!-- the GUID prefix the clients expect of server 0 (fast-discovery-server -i 0 alone gives
             it; with -x the profile must state it) -->
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>scantwin_udp_hosts</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <propertiesPolicy>
          <properties>
            <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_ca</name><value>file://ca.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name><value>file://discovery_server/cert.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.private_key</name><value>file://discovery_server/key.pem</value></property>
            <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name><value>file://ca.pem</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.governance</name><value>file://governance.p7s</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions</name><value>file://permissions.p7s</value></property>
            <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>

    <participant profile_name="scantwin_discovery_server_1">
      <rtps>
        <name>scantwin discovery server 1</name>
        <!-- the GUID prefix the clients expect of server 1 (fast-discovery-server -i 1 alone gives
             it; with -x the profile must state it) -->
        <prefix>44.53.01.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config>
            <discoveryProtocol>SERVER</discoveryProtocol>
            <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports>
          <transport_id>scantwin_udp_hosts</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <propertiesPolicy>
          <properties>
            <property><name>dds.sec.auth.plugin</name><value>builtin.PKI-DH</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_ca</name><value>file://ca.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.identity_certificate</name><value>file://discovery_server/cert.pem</value></property>
            <property><name>dds.sec.auth.builtin.PKI-DH.private_key</name><value>file://discovery_server/key.pem</value></property>
            <property><name>dds.sec.access.plugin</name><value>builtin.Access-Permissions</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions_ca</name><value>file://ca.pem</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.governance</name><value>file://governance.p7s</value></property>
            <property><name>dds.sec.access.builtin.Access-Permissions.permissions</name><value>file://permissions.p7s</value></property>
            <property><name>dds.sec.crypto.plugin</name><value>builtin.AES-GCM-GMAC</value></property>
          </properties>
        </propertiesPolicy>
      </rtps>
    </participant>
  </profiles>
</dds>
