<?xml version="1.0" encoding="UTF-8"?>
<!-- The default study road's end points (docs/traffic.md, "The road"). The edge runs along the
     left road edge Y = +3, so that its two lanes of 4 m lie at Y = +1 (lane 1) and Y = -3
     (lane 0): the paper's road. netconvert keeps these coordinates with
     offset.disable-normalization, so SUMO's frame is the ECU's. Keep in step with road.hpp. -->
<nodes>
  <node id="start" x="-300" y="3"/>
  <node id="end" x="2700" y="3"/>
</nodes>
