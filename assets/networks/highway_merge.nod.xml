<?xml version="1.0" encoding="UTF-8"?>
<!-- ogmsim bundled network: highway_merge (netconvert plain nodes) -->
<nodes>
    <node id="H0" x="-900.00" y="0.00" z="0.00" type="dead_end"/>
    <node id="M" x="0.00" y="0.00" z="0.00" type="priority"/>
    <node id="A" x="250.00" y="0.00" z="0.00" type="priority"/>
    <node id="H1" x="1000.00" y="0.00" z="0.00" type="dead_end"/>
    <node id="R0" x="-500.00" y="-90.00" z="-6.00" type="dead_end"/>
</nodes>
