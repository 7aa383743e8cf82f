<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS 0.10 configuration: keep all DDS traffic of gptd, gptctl,
     gpt-record and the tests on the loopback interface.
     Use it with  CYCLONEDDS_URI=file://$PWD/config/dds/loopback.xml
     lo is not multicast-capable; Cyclone then discovers peers by unicast
     to the local ports of every domain's participant indices (the
     Discovery settings below), which works for processes on one host.
     See docs/dds.md for running consoles and recorders on other machines. -->
<CycloneDDS xmlns="https://cdds.io/config"
            xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
            xsi:schemaLocation="https://cdds.io/config https://raw.githubusercontent.com/eclipse-cyclonedds/cyclonedds/releases/0.10.x/etc/cyclonedds.xsd">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="localhost"/>
      </Peers>
    </Discovery>
    <Tracing>
      <!-- warnings to stderr; without OutputFile Cyclone creates ./cyclonedds.log -->
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
