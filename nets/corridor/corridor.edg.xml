<?xml version="1.0" encoding="UTF-8"?>
<!-- Arterial: type "arterial" (2 lanes, 50 km/h, priority 3), both directions.
     Side streets: type "side" (1 lane, 50 km/h, priority 1), both directions. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="W_J1" from="W" to="J1" type="arterial"/>
    <edge id="J1_J2" from="J1" to="J2" type="arterial"/>
    <edge id="J2_J3" from="J2" to="J3" type="arterial"/>
    <edge id="J3_J4" from="J3" to="J4" type="arterial"/>
    <edge id="J4_J5" from="J4" to="J5" type="arterial"/>
    <edge id="J5_J6" from="J5" to="J6" type="arterial"/>
    <edge id="J6_J7" from="J6" to="J7" type="arterial"/>
    <edge id="J7_E" from="J7" to="E" type="arterial"/>
    <edge id="J1_W" from="J1" to="W" type="arterial"/>
    <edge id="J2_J1" from="J2" to="J1" type="arterial"/>
    <edge id="J3_J2" from="J3" to="J2" type="arterial"/>
    <edge id="J4_J3" from="J4" to="J3" type="arterial"/>
    <edge id="J5_J4" from="J5" to="J4" type="arterial"/>
    <edge id="J6_J5" from="J6" to="J5" type="arterial"/>
    <edge id="J7_J6" from="J7" to="J6" type="arterial"/>
    <edge id="E_J7" from="E" to="J7" type="arterial"/>
    <edge id="N1_J1" from="N1" to="J1" type="side"/>
    <edge id="J1_N1" from="J1" to="N1" type="side"/>
    <edge id="S1_J1" from="S1" to="J1" type="side"/>
    <edge id="J1_S1" from="J1" to="S1" type="side"/>
    <edge id="N2_J2" from="N2" to="J2" type="side"/>
    <edge id="J2_N2" from="J2" to="N2" type="side"/>
    <edge id="S2_J2" from="S2" to="J2" type="side"/>
    <edge id="J2_S2" from="J2" to="S2" type="side"/>
    <edge id="N3_J3" from="N3" to="J3" type="side"/>
    <edge id="J3_N3" from="J3" to="N3" type="side"/>
    <edge id="S3_J3" from="S3" to="J3" type="side"/>
    <edge id="J3_S3" from="J3" to="S3" type="side"/>
    <edge id="N4_J4" from="N4" to="J4" type="side"/>
    <edge id="J4_N4" from="J4" to="N4" type="side"/>
    <edge id="S4_J4" from="S4" to="J4" type="side"/>
    <edge id="J4_S4" from="J4" to="S4" type="side"/>
    <edge id="N5_J5" from="N5" to="J5" type="side"/>
    <edge id="J5_N5" from="J5" to="N5" type="side"/>
    <edge id="S5_J5" from="S5" to="J5" type="side"/>
    <edge id="J5_S5" from="J5" to="S5" type="side"/>
    <edge id="N6_J6" from="N6" to="J6" type="side"/>
    <edge id="J6_N6" from="J6" to="N6" type="side"/>
    <edge id="S6_J6" from="S6" to="J6" type="side"/>
    <edge id="J6_S6" from="J6" to="S6" type="side"/>
    <edge id="N7_J7" from="N7" to="J7" type="side"/>
    <edge id="J7_N7" from="J7" to="N7" type="side"/>
    <edge id="S7_J7" from="S7" to="J7" type="side"/>
    <edge id="J7_S7" from="J7" to="S7" type="side"/>
</edges>
