<?xml version="1.0" encoding="UTF-8"?>
<!-- ogmsim bundled network: intersection (netconvert plain nodes) -->
<nodes>
    <node id="C" x="0.00" y="0.00" z="0.00" type="traffic_light"/>
    <node id="N" x="0.00" y="150.00" z="0.00" type="dead_end"/>
    <node id="S" x="0.00" y="-150.00" z="0.00" type="dead_end"/>
    <node id="E" x="150.00" y="0.00" z="0.00" type="dead_end"/>
    <node id="W" x="-150.00" y="0.00" z="0.00" type="dead_end"/>
</nodes>
