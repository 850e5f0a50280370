<?xml version="1.0" encoding="UTF-8"?>
<!-- 1 lane each, 27.8 m/s (100 km/h), one direction only. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="flat" from="F0" to="F1" numLanes="1" speed="27.8" priority="1"/>
    <edge id="up"   from="H0" to="H1" numLanes="1" speed="27.8" priority="1"/>
    <edge id="down" from="H1" to="H2" numLanes="1" speed="27.8" priority="1"/>
</edges>
