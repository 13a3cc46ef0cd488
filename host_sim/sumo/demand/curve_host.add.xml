<?xml version="1.0" encoding="UTF-8"?>
<!-- host.add.xml for the curve road (docs/traffic.md, "Roads"): the route over its edges
     (host_sim/sumo/road.hpp) and the host's vehicle type, the same as in host.add.xml (keep the two
     in step). The type names no lane-change model, so SUMO's own driver of it
     (hlad-sim traffic driver lc2013 or sl2015) is LC2013 in a plain simulation and SL2015 in a
     sublane one; hlad's host is this type with SUMO's control switched off. Its size is the
     plant's car (docs/model.md, "Frame, units and road"); with sigma 0, speedFactor 1 and
     speedDev 0 SUMO's driver drives it without dawdling at exactly the speed limit, hlad's desired
     speed (SUMO's default speedDev of 0.1 would give it up to 20 m/s). -->
<additional>
  <route id="road" edges="road c1 a1 c2 s2 c3 a2 c4 s3"/>
  <vType id="host" vClass="passenger" length="4.5" width="1.8" minGap="2.5" sigma="0" speedFactor="1" speedDev="0"
         carFollowModel="Krauss" color="1,0,0"/>
</additional>
