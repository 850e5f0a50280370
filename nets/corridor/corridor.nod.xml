<?xml version="1.0" encoding="UTF-8"?>
<!-- corridor: 3 km east-west arterial (W at x=0, E at x=3000) with 7 signalised
     intersections J1..J7 (uneven spacing 300-450 m) and 200 m side streets to N_i / S_i. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="W" x="0" y="0" type="priority"/>
    <node id="J1" x="300" y="0" type="traffic_light"/>
    <node id="J2" x="700" y="0" type="traffic_light"/>
    <node id="J3" x="1050" y="0" type="traffic_light"/>
    <node id="J4" x="1500" y="0" type="traffic_light"/>
    <node id="J5" x="1900" y="0" type="traffic_light"/>
    <node id="J6" x="2300" y="0" type="traffic_light"/>
    <node id="J7" x="2700" y="0" type="traffic_light"/>
    <node id="E" x="3000" y="0" type="priority"/>
    <node id="N1" x="300" y="200" type="priority"/>
    <node id="S1" x="300" y="-200" type="priority"/>
    <node id="N2" x="700" y="200" type="priority"/>
    <node id="S2" x="700" y="-200" type="priority"/>
    <node id="N3" x="1050" y="200" type="priority"/>
    <node id="S3" x="1050" y="-200" type="priority"/>
    <node id="N4" x="1500" y="200" type="priority"/>
    <node id="S4" x="1500" y="-200" type="priority"/>
    <node id="N5" x="1900" y="200" type="priority"/>
    <node id="S5" x="1900" y="-200" type="priority"/>
    <node id="N6" x="2300" y="200" type="priority"/>
    <node id="S6" x="2300" y="-200" type="priority"/>
    <node id="N7" x="2700" y="200" type="priority"/>
    <node id="S7" x="2700" y="-200" type="priority"/>
</nodes>
