<?xml version="1.0" encoding="UTF-8"?>
<!-- straight-batt: the vehicles of straight.rou.xml, but vType car carries SUMO 1.15's battery
     device (energy model "Energy/unknown", parameters as in the SUMO 1.15 docs, Models/Electric).
     Values follow vehicles/paper-aev.xml where SUMO has a matching parameter: mass 1549 kg,
     frontal area 1.87 m2, Cd 0.42, rolling 0.021, 75 kW, pack 216 Ah * 360 V = 77760 Wh,
     start at SoC 0.9 (69984 Wh); efficiencies 0.9 * 0.9 = 0.81 (transmission * motor), regen 0.5.
     Units: capacities Wh, power W, mass kg. Note: SUMO 1.15 spells stoppingTreshold so. -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="car" vClass="passenger" accel="2.6" decel="4.5" sigma="0.5" length="4.5" minGap="2.5" maxSpeed="50" color="0,1,0" emissionClass="Energy/unknown">
        <param key="has.battery.device"      value="true"/>
        <param key="maximumBatteryCapacity"  value="77760"/>
        <param key="actualBatteryCapacity"   value="69984"/>
        <param key="maximumPower"            value="75000"/>
        <param key="vehicleMass"             value="1549"/>
        <param key="frontSurfaceArea"        value="1.87"/>
        <param key="airDragCoefficient"      value="0.42"/>
        <param key="rollDragCoefficient"     value="0.021"/>
        <param key="internalMomentOfInertia" value="0.01"/>
        <param key="radialDragCoefficient"   value="0.5"/>
        <param key="constantPowerIntake"     value="0"/>
        <param key="propulsionEfficiency"    value="0.81"/>
        <param key="recuperationEfficiency"  value="0.5"/>
        <param key="stoppingTreshold"        value="0.1"/>
    </vType>
    <route id="r_flat" edges="flat"/>
    <route id="r_hill" edges="up down"/>
    <vehicle id="flat0" type="car" route="r_flat" depart="0"   departPos="0" departSpeed="0"/>
    <vehicle id="hill0" type="car" route="r_hill" depart="0"   departPos="0" departSpeed="0"/>
    <vehicle id="flat1" type="car" route="r_flat" depart="60"  departPos="0" departSpeed="0"/>
    <vehicle id="hill1" type="car" route="r_hill" depart="60"  departPos="0" departSpeed="0"/>
    <vehicle id="flat2" type="car" route="r_flat" depart="120" departPos="0" departSpeed="0"/>
</routes>
