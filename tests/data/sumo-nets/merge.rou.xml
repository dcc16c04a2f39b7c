<?xml version="1.0" encoding="UTF-8"?>
<routes>
  <vType id="t_lane1" carFollowModel="Krauss" accel="2.600" decel="4.500" emergencyDecel="9.000" tau="1.000" minGap="2.500" sigma="0.500" speedFactor="normc(1.000,0.100,0.800,1.200)" length="5.000" width="2.000" lcStrategic="-1" lcSpeedGain="0" lcKeepRight="0" lcCooperative="0"/>
  <vType id="t_lane2" carFollowModel="Krauss" accel="2.600" decel="4.500" emergencyDecel="9.000" tau="1.000" minGap="2.500" sigma="0.500" speedFactor="normc(1.000,0.100,0.800,1.200)" length="5.000" width="2.000" lcStrategic="-1" lcSpeedGain="0" lcKeepRight="0" lcCooperative="0"/>
  <flow id="lane1" type="t_lane1" begin="1.292" end="95.000" probability="0.292" departLane="1" departSpeed="max" arrivalLane="1">
    <route edges="main_up main_merge main_down"/>
  </flow>
  <flow id="lane2" type="t_lane2" begin="1.873" end="95.000" probability="0.301" departLane="2" departSpeed="max" arrivalLane="2">
    <route edges="main_up main_merge main_down"/>
  </flow>
</routes>
