<?xml version="1.0" encoding="UTF-8"?>
<!-- ogmsim bundled network: arterial (netconvert plain nodes) -->
<nodes>
    <node id="W" x="-600.00" y="0.00" z="0.00" type="dead_end"/>
    <node id="J1" x="-300.00" y="0.00" z="3.00" type="priority"/>
    <node id="J2" x="0.00" y="0.00" z="6.00" type="traffic_light"/>
    <node id="J3" x="300.00" y="0.00" z="3.00" type="priority"/>
    <node id="E" x="600.00" y="0.00" z="0.00" type="dead_end"/>
    <node id="J1N" x="-300.00" y="120.00" z="5.00" type="dead_end"/>
    <node id="J1S" x="-300.00" y="-120.00" z="1.00" type="dead_end"/>
    <node id="J2N" x="0.00" y="120.00" z="8.00" type="dead_end"/>
    <node id="J2S" x="0.00" y="-120.00" z="4.00" type="dead_end"/>
    <node id="J3N" x="300.00" y="120.00" z="5.00" type="dead_end"/>
    <node id="J3S" x="300.00" y="-120.00" z="1.00" type="dead_end"/>
</nodes>
