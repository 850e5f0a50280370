<?xml version="1.0" encoding="UTF-8"?>
<!-- tests/bad-input: SUMO's battery device gives car0 a negative charge, -2000 of 40000 Wh,
     which SUMO 1.15 accepts and no battery holds: no start SoC (see cases.tsv). -->
<routes>
    <vType id="car" vClass="passenger" sigma="0">
        <param key="has.battery.device" value="true"/>
        <param key="maximumBatteryCapacity" value="40000"/>
        <param key="actualBatteryCapacity" value="-2000"/>
    </vType>
    <route id="r_flat" edges="flat"/>
    <vehicle id="car0" type="car" route="r_flat" depart="0" departPos="0" departSpeed="0"/>
</routes>
