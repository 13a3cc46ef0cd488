<?xml version="1.0" encoding="UTF-8"?>
<!-- The motorway: three lanes of 4 m, speed limit 33 m/s (119 km/h; docs/traffic.md, "Roads").
     Trucks may use the right lane only (as on motorways with a lorry overtaking ban), so
     the middle and left lanes carry the cars and vans. -->
<edges>
  <edge id="road" from="start" to="end" numLanes="3" speed="33.0" width="4.0">
    <lane index="1" disallow="truck"/>
    <lane index="2" disallow="truck"/>
  </edge>
</edges>
