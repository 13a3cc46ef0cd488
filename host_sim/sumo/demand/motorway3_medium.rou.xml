<?xml version="1.0" encoding="UTF-8"?>
<!-- Density 'medium' on the three-lane motorway: 1800 veh/h over the three lanes (as many per lane as
     on the two-lane road), 80 % cars, 10 % vans, 10 % trucks (the types in traffic.add.xml; their
     speedFactor of the 33 m/s limit; docs/traffic.md, "Roads"), each class a Poisson stream
     (period exp(rate), rate in veh/s). Trucks enter on the right lane and stay there (the net
     allows them no other); every vehicle at the highest safe speed up to its desired one. -->
<routes>
  <flow id="cars" type="car" route="road" begin="0" end="3600" period="exp(0.4)" departLane="random" departSpeed="max"/>
  <flow id="vans" type="van" route="road" begin="0" end="3600" period="exp(0.05)" departLane="random" departSpeed="max"/>
  <flow id="trucks" type="truck" route="road" begin="0" end="3600" period="exp(0.05)" departLane="0" departSpeed="max"/>
</routes>
