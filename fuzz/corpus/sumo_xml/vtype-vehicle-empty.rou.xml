<?xml version="1.0" encoding="UTF-8"?>
<!-- tests/bad-input: the vType names its vehicle file with the parameter aev.vehicle (path relative to the sumocfg's folder). -->
<routes>
    <vType id="car" vClass="passenger" accel="2.6" decel="4.5" sigma="0">
        <param key="aev.vehicle" value=""/>
    </vType>
    <route id="r_flat" edges="flat"/>
    <vehicle id="flat0" type="car" route="r_flat" depart="0" departPos="0" departSpeed="0"/>
    <vehicle id="flat1" type="car" route="r_flat" depart="5" departPos="0" departSpeed="0"/>
</routes>
