<?xml version="1.0" encoding="UTF-8"?>
<types xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/types_file.xsd">
    <type id="arterial" numLanes="2" speed="13.89" priority="3"/>
    <type id="side"     numLanes="1" speed="13.89" priority="1"/>
</types>
