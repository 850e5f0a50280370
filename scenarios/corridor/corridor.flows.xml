<?xml version="1.0" encoding="UTF-8"?>
<!-- Demand of the corridor scenario (input of nets/corridor/build.sh, routed by duarouter).
     Counts are fixed (vehsPerHour over 0-1800 s); departure times are drawn by duarouter
     (option randomize-flows, seed 42). Mostly arterial through traffic (eastbound heavier,
     so the green wave is timed for it), plus turning and side-street traffic. -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="car" vClass="passenger" accel="2.6" decel="4.5" sigma="0.5" length="4.5" minGap="2.5" maxSpeed="50" color="1,1,0"/>
    <vType id="delivery" vClass="delivery" accel="1.8" decel="4.0" sigma="0.5" length="6.5" minGap="2.5" maxSpeed="36" guiShape="delivery" color="0,0.6,1"/>
    <!-- arterial through traffic -->
    <flow id="WE" type="car" from="W_J1" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="420"/>
    <flow id="WE_del" type="delivery" from="W_J1" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="30"/>
    <flow id="EW" type="car" from="E_J7" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="330"/>
    <flow id="EW_del" type="delivery" from="E_J7" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <!-- arterial traffic turning off into side streets -->
    <flow id="W_N4" type="car" from="W_J1" to="J4_N4" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="30"/>
    <flow id="W_S6" type="car" from="W_J1" to="J6_S6" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="30"/>
    <flow id="E_S2" type="car" from="E_J7" to="J2_S2" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="30"/>
    <flow id="E_N5" type="car" from="E_J7" to="J5_N5" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="30"/>
    <!-- side-street traffic: N_i -> E end, S_i -> W end, N_i -> S_i crossing -->
    <flow id="N1_E" type="car" from="N1_J1" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="S1_W" type="car" from="S1_J1" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="N1_S1" type="car" from="N1_J1" to="J1_S1" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="10"/>
    <flow id="N2_E" type="car" from="N2_J2" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="S2_W" type="car" from="S2_J2" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="N2_S2" type="car" from="N2_J2" to="J2_S2" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="10"/>
    <flow id="N3_E" type="car" from="N3_J3" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="S3_W" type="car" from="S3_J3" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="N3_S3" type="car" from="N3_J3" to="J3_S3" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="10"/>
    <flow id="N4_E" type="car" from="N4_J4" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="S4_W" type="car" from="S4_J4" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="N4_S4" type="car" from="N4_J4" to="J4_S4" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="10"/>
    <flow id="N5_E" type="car" from="N5_J5" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="S5_W" type="car" from="S5_J5" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="N5_S5" type="car" from="N5_J5" to="J5_S5" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="10"/>
    <flow id="N6_E" type="car" from="N6_J6" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="S6_W" type="car" from="S6_J6" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="N6_S6" type="car" from="N6_J6" to="J6_S6" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="10"/>
    <flow id="N7_E" type="car" from="N7_J7" to="J7_E" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="S7_W" type="car" from="S7_J7" to="J1_W" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="20"/>
    <flow id="N7_S7" type="car" from="N7_J7" to="J7_S7" begin="0" end="1800" departLane="best" departSpeed="max" vehsPerHour="10"/>
</routes>
