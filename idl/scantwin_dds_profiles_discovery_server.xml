<?xml version="1.0" encoding="UTF-8" ?>
<!--
  ScanTwin Fast DDS profiles for several hosts (Fast DDS 2.9 XML): UDPv4 unicast between hosts,
  discovery through Fast DDS Discovery Server (two redundant servers), never multicast.
  Use: give every ScanTwin process this file as its dds-profiles flag (same profile names as
  idl/scantwin_dds_profiles.xml, so nothing else changes); the servers are `fast-discovery-server`
  (Debian fastdds-tools). Insecure only (the processes' insecure flag) on Fast DDS 2.9: DDS-Security
  through a discovery server fails there (measured: PKI-DH rewrites the server's GUID prefix, the
  security manager refuses the server's endpoints, nothing matches; secure discovery servers came
  with Fast DDS 2.10). The secure multi-host profile is idl/scantwin_dds_profiles_hosts.xml.
  How to deploy on real hosts: docs/deploy-multihost.md.

  Participant profile scantwin_participant: a discovery CLIENT of the two servers below.
    server 0: GUID prefix 44.53.00.5f.45.50.52.4f.53.49.4d.41 (`fast-discovery-server -i 0`)
              at 10.77.0.1:11811
    server 1: GUID prefix 44.53.01.5f.45.50.52.4f.53.49.4d.41 (`fast-discovery-server -i 1`)
              at 10.77.0.2:11811
    The addresses are the ones tests/system/multihost_run.sh gives its network namespaces; on
    real hosts replace them with your servers' addresses (docs/deploy-multihost.md). The server
    list is in this file, not in ROS_DISCOVERY_SERVER, on purpose: Fast DDS 2.9 reads that
    variable only for SIMPLE (or SERVER) profiles and turns a SIMPLE participant into a client
    (fastdds/rtps/attributes/ServerAttributes.h), so a profile relying on it falls back to SIMPLE
    discovery, i.e. multicast onto the LAN, wherever the variable is missing. A CLIENT profile
    ignores the variable and never multicasts.
    Every client talks to both servers: each server knows every participant, so when one dies the
    other still serves the participants started later (tests/system/multihost_run.sh kills
    server 0 mid-run). Participants already matched exchange data directly (unicast between
    their hosts), not through a server.
    UDPv4 on every interface of the host (no whitelist: the address differs per host; Fast DDS
    announces the host's non-loopback addresses); no multicast locator anywhere (a CLIENT has no
    multicast metatraffic, and no profile here adds a multicast default locator); Fast DDS's
    built-in transports off. The participant's ports follow from the domain id d and the
    participant id p (RTPS 9.6.1.1): metatraffic unicast 7400 + 250 d + 10 + 2 p, user unicast
    7400 + 250 d + 11 + 2 p.
  Shared memory: off (the processes are on different hosts).
  Writer/reader profiles: identical to idl/scantwin_dds_profiles.xml (ctest
  dds_profiles_discovery_server_consistent compares them); their rationale is there.
  DDS-Security (Fast DDS >= 2.10 only, see above): the bus adds the run's security properties to
  this profile's QoS as with the default file (FastDdsBusOptions::security); the servers then need
  an identity of the same CA and idl/scantwin_discovery_server.xml (docs/deploy-multihost.md).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>scantwin_udp_hosts</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <maxInitialPeersRange>32</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="scantwin_participant">
      <rtps>
        <builtin>
          <discovery_config>
            <discoveryProtocol>CLIENT</discoveryProtocol>
            <discoveryServersList>
              <RemoteServer prefix="44.53.00.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.77.0.1</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
              <RemoteServer prefix="44.53.01.5f.45.50.52.4f.53.49.4d.41">
                <metatrafficUnicastLocatorList>
                  <locator><udpv4><address>10.77.0.2</address><port>11811</port></udpv4></locator>
                </metatrafficUnicastLocatorList>
              </RemoteServer>
            </discoveryServersList>
            <!-- how often a client pings a server it has not heard from (a restarted server is
                 found within this period) -->
            <clientAnnouncementPeriod><sec>0</sec><nanosec>250000000</nanosec></clientAnnouncementPeriod>
            <leaseDuration><sec>2</sec><nanosec>0</nanosec></leaseDuration>
            <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
          </discovery_config>
          <!-- unicast only: an explicit metatraffic unicast locator keeps Fast DDS from adding
               its default multicast one (239.255.0.1, port 7400 + 250 d), which a CLIENT gets in
               2.9 otherwise (measured: the client joined 239.255.0.1). Address 0.0.0.0: every
               interface of this host, announced by its own addresses; port: from the domain
               and participant id. -->
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <defaultUnicastLocatorList>
          <locator><udpv4><address>0.0.0.0</address></udpv4></locator>
        </defaultUnicastLocatorList>
        <userTransports>
          <transport_id>scantwin_udp_hosts</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <!-- Error chunks (~48 KB each at 1000 samples x 6 axes x 8 B). -->
    <data_writer profile_name="scantwin_errors">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>512</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>512</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>512</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>50000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="scantwin_errors">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>512</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>512</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>512</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Frequency responses and filter sets: the current one, also for late joiners. -->
    <data_writer profile_name="scantwin_latched">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="scantwin_latched">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED_WITH_REALLOC</historyMemoryPolicy>
    </data_reader>

    <!-- Status and heartbeats: the recent events (e.g. rejections), also for late joiners. -->
    <data_writer profile_name="scantwin_status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="scantwin_status">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- Design requests (designer request -> designer serve): commands, so VOLATILE (a designer
         started later does not act on an old request); RELIABLE, the requester waits for a match. -->
    <data_writer profile_name="scantwin_requests">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="scantwin_requests">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>16</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>

    <!-- RMS reports of the monitor. -->
    <data_writer profile_name="scantwin_rms">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>1</sec><nanosec>0</nanosec></max_blocking_time>
        </reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
          <announcement_period><sec>0</sec><nanosec>250000000</nanosec></announcement_period>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <!-- As the other writers: Fast DDS's default of 3 s left a lost last report unrepaired for
           seconds (a reader sees a gap only when a later sample or heartbeat arrives). -->
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
    <data_reader profile_name="scantwin_rms">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>256</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <liveliness>
          <kind>AUTOMATIC</kind>
          <lease_duration><sec>1</sec><nanosec>0</nanosec></lease_duration>
        </liveliness>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
    </data_reader>
  </profiles>
</dds>
