<?xml version="1.0" encoding="UTF-8"?>
<!-- Density 'medium': 1200 veh/h over both lanes, 80 % cars, 10 % vans, 10 % trucks (the types in
     traffic.add.xml; docs/traffic.md, "Demand"), each class arriving as a Poisson stream
     (period exp(rate), rate in veh/s), so that platoons and gaps vary from seed to seed. Trucks
     enter on the right lane; every vehicle at the highest safe speed up to its desired one. -->
<routes>
  <flow id="cars" type="car" route="road" begin="0" end="3600" period="exp(0.266667)" departLane="random" departSpeed="max"/>
  <flow id="vans" type="van" route="road" begin="0" end="3600" period="exp(0.033333)" departLane="random" departSpeed="max"/>
  <flow id="trucks" type="truck" route="road" begin="0" end="3600" period="exp(0.033333)" departLane="0" departSpeed="max"/>
</routes>
