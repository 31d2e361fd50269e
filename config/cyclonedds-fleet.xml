<?xml version="1.0" encoding="UTF-8"?>
<!-- Cyclone DDS for a fleet on one network: Cyclone's default discovery (multicast SPDP
     on the default interface), data by unicast, and a participant lease of 60 s, so
     that a robot cut off the network for up to a minute (Wi-Fi lost, a cable, a switch
     restarting) is not forgotten: when it is back, the samples it missed (a new map
     version) reach it by the reliable protocol, without a new discovery. Multicast
     data would not reach a robot whose interface came back as a new one. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <AllowMulticast>spdp</AllowMulticast>
    </General>
    <Discovery>
      <LeaseDuration>60 s</LeaseDuration>
    </Discovery>
  </Domain>
</CycloneDDS>
