<?xml version="1.0" encoding="UTF-8"?>
<!-- Demand of the hilly scenario (input of nets/hilly/build.sh, routed by duarouter).
     Fixed counts (vehsPerHour over 0-1440 s: 30 per east-west stream, 20 per summit stream, 15 laps), departure times drawn by duarouter
     (option randomize-flows, seed 42). The via edges force each stream over a given hill.
     Access roads: AE (east, z 0 m), AW (west, z 15 m). -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="car" vClass="passenger" accel="2.6" decel="4.5" sigma="0.5" length="4.5" minGap="2.5" maxSpeed="50" color="1,1,0"/>
    <!-- east <-> west over the north hill (climb to 62.5 m at up to 7.2 %, descent at up to 8 %) -->
    <flow id="E_north_W" type="car" from="AE_R0" to="R8_AW" via="R0_R4 R4_R8" begin="0" end="1440" vehsPerHour="75" departLane="best" departSpeed="max"/>
    <flow id="W_north_E" type="car" from="AW_R8" to="R0_AE" via="R8_R4 R4_R0" begin="0" end="1440" vehsPerHour="75" departLane="best" departSpeed="max"/>
    <!-- east <-> west over the south hill (plateau at 45 m) -->
    <flow id="E_south_W" type="car" from="AE_R0" to="R8_AW" via="R0_R12 R12_R8" begin="0" end="1440" vehsPerHour="75" departLane="best" departSpeed="max"/>
    <flow id="W_south_E" type="car" from="AW_R8" to="R0_AE" via="R8_R12 R12_R0" begin="0" end="1440" vehsPerHour="75" departLane="best" departSpeed="max"/>
    <!-- over the summit C (95 m): north hill, summit road, down to the south junction -->
    <flow id="E_summit_W" type="car" from="AE_R0" to="R8_AW" via="R0_R4 R4_C C_R12 R12_R8" begin="0" end="1440" vehsPerHour="50" departLane="best" departSpeed="max"/>
    <flow id="W_summit_E" type="car" from="AW_R8" to="R0_AE" via="R8_R12 R12_C C_R4 R4_R0" begin="0" end="1440" vehsPerHour="50" departLane="best" departSpeed="max"/>
    <!-- a full lap of the ring, counter-clockwise, from and back to AE -->
    <flow id="E_lap" type="car" from="AE_R0" to="R0_AE" via="R0_R4 R4_R8 R8_R12 R12_R0" begin="0" end="1440" vehsPerHour="37.5" departLane="best" departSpeed="max"/>
</routes>
