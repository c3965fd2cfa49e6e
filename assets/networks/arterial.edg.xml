<?xml version="1.0" encoding="UTF-8"?>
<!-- ogmsim bundled network: arterial (netconvert plain edges) -->
<edges>
    <edge id="W_J1" from="W" to="J1" numLanes="3" speed="16.67"/>
    <edge id="J1_W" from="J1" to="W" numLanes="3" speed="16.67"/>
    <edge id="J1_J2" from="J1" to="J2" numLanes="3" speed="16.67"/>
    <edge id="J2_J1" from="J2" to="J1" numLanes="3" speed="16.67"/>
    <edge id="J2_J3" from="J2" to="J3" numLanes="3" speed="16.67"/>
    <edge id="J3_J2" from="J3" to="J2" numLanes="3" speed="16.67"/>
    <edge id="J3_E" from="J3" to="E" numLanes="3" speed="16.67"/>
    <edge id="E_J3" from="E" to="J3" numLanes="3" speed="16.67"/>
    <edge id="J1N_J1" from="J1N" to="J1" numLanes="1" speed="11.11"/>
    <edge id="J1_J1N" from="J1" to="J1N" numLanes="1" speed="11.11"/>
    <edge id="J1S_J1" from="J1S" to="J1" numLanes="1" speed="11.11"/>
    <edge id="J1_J1S" from="J1" to="J1S" numLanes="1" speed="11.11"/>
    <edge id="J2N_J2" from="J2N" to="J2" numLanes="1" speed="11.11"/>
    <edge id="J2_J2N" from="J2" to="J2N" numLanes="1" speed="11.11"/>
    <edge id="J2S_J2" from="J2S" to="J2" numLanes="1" speed="11.11"/>
    <edge id="J2_J2S" from="J2" to="J2S" numLanes="1" speed="11.11"/>
    <edge id="J3N_J3" from="J3N" to="J3" numLanes="1" speed="11.11"/>
    <edge id="J3_J3N" from="J3" to="J3N" numLanes="1" speed="11.11"/>
    <edge id="J3S_J3" from="J3S" to="J3" numLanes="1" speed="11.11"/>
    <edge id="J3_J3S" from="J3" to="J3S" numLanes="1" speed="11.11"/>
</edges>
