<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS configuration for the demo, the tests and single-host installs: all traffic on the
     loopback interface, multicast off, unicast discovery with 127.0.0.1 as the only peer.
     MaxAutoParticipantIndex is raised from 9 so that a whole fleet of processes fits in one domain
     (each participant takes one index, i.e. one port pair, on unicast loopback). -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
      <MaxMessageSize>65500B</MaxMessageSize>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>100</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
      <LeaseDuration>2s</LeaseDuration>
    </Discovery>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
