<?xml version="1.0" encoding="UTF-8"?>
<!-- ogmsim bundled network: highway_merge (netconvert plain edges) -->
<edges>
    <edge id="main_in" from="H0" to="M" numLanes="3" speed="33.33"/>
    <edge id="merge" from="M" to="A" numLanes="4" speed="33.33"/>
    <edge id="main_out" from="A" to="H1" numLanes="3" speed="33.33"/>
    <edge id="ramp" from="R0" to="M" numLanes="1" speed="22.22" shape="-500.00,-90.00,-6.00 -300.00,-52.00,-4.50 -160.00,-22.00,-2.20 -60.00,-6.00,-0.60 0.00,0.00,0.00"/>
</edges>
