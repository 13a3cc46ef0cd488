<?xml version="1.0" encoding="UTF-8"?>
<!-- The motorway's end points (docs/traffic.md, "Roads"). The edge runs along the left road edge
     Y = +7, so that its three lanes of 4 m lie at Y = -3 (lane 0), +1 and +5: the ECU's lanes
     (right_lane_centre + k lane_width). Keep in step with host_sim/sumo/road.hpp (kRoads). -->
<nodes>
  <node id="start" x="-300" y="7"/>
  <node id="end" x="4700" y="7"/>
</nodes>
