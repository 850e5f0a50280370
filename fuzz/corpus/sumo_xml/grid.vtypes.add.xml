<?xml version="1.0" encoding="UTF-8"?>
<!-- Vehicle types of the grid scenario (hand-written input, read by duarouter and sumo).
     car:      the default passenger car (vehicles the plugin models as AEVs).
     car_fast: a livelier passenger car, only used through the distribution "mix".
     delivery: a delivery van (vClass delivery) for mixed-fleet tests.
     mix:      vTypeDistribution {car 0.7, car_fast 0.3}. -->
<additional>
    <vType id="car" vClass="passenger" accel="2.6" decel="4.5" sigma="0.5" length="4.5" minGap="2.5" maxSpeed="50" color="1,1,0"/>
    <vType id="car_fast" vClass="passenger" accel="3.5" decel="4.5" sigma="0.3" length="4.5" minGap="2.0" maxSpeed="50" speedFactor="1.1" color="1,0,0"/>
    <vType id="delivery" vClass="delivery" accel="1.8" decel="4.0" sigma="0.5" length="6.5" minGap="2.5" maxSpeed="36" guiShape="delivery" color="0,0.6,1"/>
    <vTypeDistribution id="mix" vTypes="car car_fast" probabilities="0.7 0.3"/>
</additional>
