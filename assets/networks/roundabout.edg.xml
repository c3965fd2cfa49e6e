<?xml version="1.0" encoding="UTF-8"?>
<!-- ogmsim bundled network: roundabout (netconvert plain edges) -->
<edges>
    <edge id="ring_RE_RN" from="RE" to="RN" numLanes="1" speed="8.33" shape="30.00,0.00,0.00 29.42,5.85,0.00 27.72,11.48,0.00 24.94,16.67,0.00 21.21,21.21,0.00 16.67,24.94,0.00 11.48,27.72,0.00 5.85,29.42,0.00 0.00,30.00,0.00"/>
    <edge id="ring_RN_RW" from="RN" to="RW" numLanes="1" speed="8.33" shape="0.00,30.00,0.00 -5.85,29.42,0.00 -11.48,27.72,0.00 -16.67,24.94,0.00 -21.21,21.21,0.00 -24.94,16.67,0.00 -27.72,11.48,0.00 -29.42,5.85,0.00 -30.00,0.00,0.00"/>
    <edge id="ring_RW_RS" from="RW" to="RS" numLanes="1" speed="8.33" shape="-30.00,0.00,0.00 -29.42,-5.85,0.00 -27.72,-11.48,0.00 -24.94,-16.67,0.00 -21.21,-21.21,0.00 -16.67,-24.94,0.00 -11.48,-27.72,0.00 -5.85,-29.42,0.00 -0.00,-30.00,0.00"/>
    <edge id="ring_RS_RE" from="RS" to="RE" numLanes="1" speed="8.33" shape="-0.00,-30.00,0.00 5.85,-29.42,0.00 11.48,-27.72,0.00 16.67,-24.94,0.00 21.21,-21.21,0.00 24.94,-16.67,0.00 27.72,-11.48,0.00 29.42,-5.85,0.00 30.00,-0.00,0.00"/>
    <edge id="e_in" from="E" to="RE" numLanes="2" speed="13.89"/>
    <edge id="e_out" from="RE" to="E" numLanes="2" speed="13.89"/>
    <edge id="n_in" from="N" to="RN" numLanes="2" speed="13.89"/>
    <edge id="n_out" from="RN" to="N" numLanes="2" speed="13.89"/>
    <edge id="w_in" from="W" to="RW" numLanes="2" speed="13.89"/>
    <edge id="w_out" from="RW" to="W" numLanes="2" speed="13.89"/>
    <edge id="s_in" from="S" to="RS" numLanes="2" speed="13.89"/>
    <edge id="s_out" from="RS" to="S" numLanes="2" speed="13.89"/>
    <roundabout nodes="RE RN RW RS" edges="ring_RE_RN ring_RN_RW ring_RW_RS ring_RS_RE"/>
</edges>
