<?xml version="1.0" encoding="UTF-8"?>
<!-- ogmsim bundled network: roundabout (netconvert plain nodes) -->
<nodes>
    <node id="RE" x="30.00" y="0.00" z="0.00" type="priority"/>
    <node id="RN" x="0.00" y="30.00" z="0.00" type="priority"/>
    <node id="RW" x="-30.00" y="0.00" z="0.00" type="priority"/>
    <node id="RS" x="-0.00" y="-30.00" z="0.00" type="priority"/>
    <node id="E" x="160.00" y="0.00" z="0.00" type="dead_end"/>
    <node id="N" x="0.00" y="160.00" z="0.00" type="dead_end"/>
    <node id="W" x="-160.00" y="0.00" z="0.00" type="dead_end"/>
    <node id="S" x="-0.00" y="-160.00" z="0.00" type="dead_end"/>
</nodes>
