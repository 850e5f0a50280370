<?xml version="1.0" encoding="UTF-8"?>
<!-- straight: two independent straight roads 100 m apart.
     Road 1 (y = 0):    F0 -> F1, 2000 m, flat.
     Road 2 (y = -100): H0 -> H1 1000 m climbing 60 m (+6 %), H1 -> H2 1000 m back down (-6 %). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="F0" x="0"    y="0"    z="0"  type="priority"/>
    <node id="F1" x="2000" y="0"    z="0"  type="priority"/>
    <node id="H0" x="0"    y="-100" z="0"  type="priority"/>
    <node id="H1" x="1000" y="-100" z="60" type="priority"/>
    <node id="H2" x="2000" y="-100" z="0"  type="priority"/>
</nodes>
