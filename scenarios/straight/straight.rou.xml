<?xml version="1.0" encoding="UTF-8"?>
<!-- straight: 5 cars at fixed departure times, all from standstill at the start of their road.
     flat*: 2000 m flat road (edge flat); hill*: 1000 m at +6 % then 1000 m at -6 % (edges up, down). -->
<routes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/routes_file.xsd">
    <vType id="car" vClass="passenger" accel="2.6" decel="4.5" sigma="0.5" length="4.5" minGap="2.5" maxSpeed="50" color="1,1,0"/>
    <route id="r_flat" edges="flat"/>
    <route id="r_hill" edges="up down"/>
    <vehicle id="flat0" type="car" route="r_flat" depart="0"   departPos="0" departSpeed="0"/>
    <vehicle id="hill0" type="car" route="r_hill" depart="0"   departPos="0" departSpeed="0"/>
    <vehicle id="flat1" type="car" route="r_flat" depart="60"  departPos="0" departSpeed="0"/>
    <vehicle id="hill1" type="car" route="r_hill" depart="60"  departPos="0" departSpeed="0"/>
    <vehicle id="flat2" type="car" route="r_flat" depart="120" departPos="0" departSpeed="0"/>
</routes>
