<?xml version="1.0" encoding="UTF-8"?>
<!-- The one edge: two lanes of 4 m, speed limit v_max = 16.67 m/s (docs/model.md, "Frame, units
     and road"). -->
<edges>
  <edge id="road" from="start" to="end" numLanes="2" speed="16.67" width="4.0"/>
</edges>
