<?xml version="1.0" encoding="UTF-8"?>
<routes>
    <vTypeDistribution id="mix">
        <vType id="ev" vClass="passenger" probability="0.5">
            <param key="aev.vehicle" value="paper-aev.xml"/>
        </vType>
        <vType id="ice" vClass="passenger" probability="0.5"/>
    </vTypeDistribution>
    <vTypeDistribution id="alias" vTypes="ev ice" probabilities="0.3 0.7"/>
    <vType id="van" vClass="delivery"><param key="aev.vehicle" value="/abs/van.xml"/></vType>
    <route id="r" edges="a b"/>
    <vehicle id="v0" type="mix" route="r" depart="0"/>
    <trip id="t0" type="van" from="a" to="b" depart="1"/>
    <flow id="f" type="alias" route="r" begin="0" end="10" number="3"/>
    <person id="p"><walk edges="a"/></person>
</routes>
