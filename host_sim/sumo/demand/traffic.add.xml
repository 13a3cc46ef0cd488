<?xml version="1.0" encoding="UTF-8"?>
<!-- The default traffic's vehicle types (docs/traffic.md, "Demand"): Krauss car following with
     SUMO's default driver imperfection, no lane-change model named (LC2013 in a plain
     simulation, SL2015 in a sublane one). Desired speeds are speedFactor x 16.67 m/s: cars around
     the limit, slow vans and slower trucks (the slowest 0.6 x 16.67 = 10 m/s, which sizes the
     warm-up: host_sim/sumo/road.hpp). Lengths and widths stay inside the ECU's object
     plausibility ranges (2..12 m, 0.5..2.6 m: docs/model.md, "Supervisor and modes"). -->
<additional>
  <vType id="car" vClass="passenger" length="4.5" width="1.8" carFollowModel="Krauss"
         speedFactor="normc(1.0,0.1,0.8,1.2)" color="0.8,0.8,0.8"/>
  <vType id="van" vClass="delivery" length="6.0" width="2.0" accel="2.0" decel="4.0" carFollowModel="Krauss"
         speedFactor="normc(0.85,0.05,0.75,0.95)" color="0.4,0.6,1"/>
  <vType id="truck" vClass="truck" length="10.0" width="2.5" accel="1.1" decel="4.0" carFollowModel="Krauss"
         speedFactor="normc(0.7,0.05,0.6,0.8)" color="1,0.8,0.2"/>
</additional>
