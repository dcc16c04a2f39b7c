<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-24 11:09:01 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="exp/intersection/intersection.nod.xml"/>
        <edge-files value="exp/intersection/intersection.edg.xml"/>
        <connection-files value="exp/intersection/intersection.con.xml"/>
    </input>

    <output>
        <output-file value="exp/intersection/intersection.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</configuration>
-->

<net version="1.9" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="-50.00,60.00,50.00,140.00" origBoundary="-50.00,60.00,50.00,140.00" projParameter="!"/>

    <edge id=":centre_0" function="internal">
        <lane id=":centre_0_0" index="0" speed="6.51" length="9.03" width="3.20" shape="-1.60,110.40 -1.95,107.95 -3.00,106.20 -4.75,105.15 -7.20,104.80"/>
    </edge>
    <edge id=":centre_1" function="internal">
        <lane id=":centre_1_0" index="0" speed="13.89" length="20.80" width="3.20" shape="-1.60,110.40 -1.60,89.60"/>
    </edge>
    <edge id=":centre_2" function="internal">
        <lane id=":centre_2_0" index="0" speed="8.67" length="16.85" width="3.20" shape="-1.60,110.40 -1.05,105.15 0.60,101.40 3.35,99.15 7.20,98.40"/>
    </edge>
    <edge id=":centre_3" function="internal">
        <lane id=":centre_3_0" index="0" speed="6.51" length="9.03" width="3.20" shape="7.20,104.80 4.75,105.15 3.00,106.20 1.95,107.95 1.60,110.40"/>
    </edge>
    <edge id=":centre_4" function="internal">
        <lane id=":centre_4_0" index="0" speed="13.89" length="14.40" width="3.20" shape="7.20,104.80 -7.20,104.80"/>
        <lane id=":centre_4_1" index="1" speed="13.89" length="14.40" width="3.20" shape="7.20,101.60 -7.20,101.60"/>
    </edge>
    <edge id=":centre_6" function="internal">
        <lane id=":centre_6_0" index="0" speed="8.67" length="3.71" width="3.20" shape="7.20,101.60 3.56,100.89"/>
    </edge>
    <edge id=":centre_14" function="internal">
        <lane id=":centre_14_0" index="0" speed="8.67" length="13.14" width="3.20" shape="3.56,100.89 3.35,100.85 0.60,98.60 -1.05,94.85 -1.60,89.60"/>
    </edge>
    <edge id=":centre_7" function="internal">
        <lane id=":centre_7_0" index="0" speed="6.51" length="9.03" width="3.20" shape="1.60,89.60 1.95,92.05 3.00,93.80 4.75,94.85 7.20,95.20"/>
    </edge>
    <edge id=":centre_8" function="internal">
        <lane id=":centre_8_0" index="0" speed="13.89" length="20.80" width="3.20" shape="1.60,89.60 1.60,110.40"/>
    </edge>
    <edge id=":centre_9" function="internal">
        <lane id=":centre_9_0" index="0" speed="8.67" length="16.85" width="3.20" shape="1.60,89.60 1.05,94.85 -0.60,98.60 -3.35,100.85 -7.20,101.60"/>
    </edge>
    <edge id=":centre_10" function="internal">
        <lane id=":centre_10_0" index="0" speed="6.51" length="9.03" width="3.20" shape="-7.20,95.20 -4.75,94.85 -3.00,93.80 -1.95,92.05 -1.60,89.60"/>
    </edge>
    <edge id=":centre_11" function="internal">
        <lane id=":centre_11_0" index="0" speed="13.89" length="14.40" width="3.20" shape="-7.20,95.20 7.20,95.20"/>
        <lane id=":centre_11_1" index="1" speed="13.89" length="14.40" width="3.20" shape="-7.20,98.40 7.20,98.40"/>
    </edge>
    <edge id=":centre_13" function="internal">
        <lane id=":centre_13_0" index="0" speed="8.67" length="3.71" width="3.20" shape="-7.20,98.40 -3.56,99.11"/>
    </edge>
    <edge id=":centre_15" function="internal">
        <lane id=":centre_15_0" index="0" speed="8.67" length="13.14" width="3.20" shape="-3.56,99.11 -3.35,99.15 -0.60,101.40 1.05,105.15 1.60,110.40"/>
    </edge>

    <edge id="from_east" from="from_east.start" to="centre" priority="2" spreadType="center" shape="50.00,103.20 48.05,103.20 46.11,103.20 44.16,103.20 42.22,103.20 40.27,103.20 38.33,103.20 36.38,103.20 34.44,103.20 32.49,103.20 30.55,103.20 28.60,103.20 26.66,103.20 24.71,103.20 22.76,103.20 20.82,103.20 18.87,103.20 16.93,103.20 14.98,103.20 13.04,103.20 11.09,103.20 9.14,103.20 7.20,103.20">
        <lane id="from_east_0" index="0" speed="13.89" length="42.80" width="3.20" shape="50.00,104.80 48.05,104.80 46.11,104.80 44.16,104.80 42.22,104.80 40.27,104.80 38.33,104.80 36.38,104.80 34.44,104.80 32.49,104.80 30.55,104.80 28.60,104.80 26.66,104.80 24.71,104.80 22.76,104.80 20.82,104.80 18.87,104.80 16.93,104.80 14.98,104.80 13.04,104.80 11.09,104.80 9.14,104.80 7.20,104.80"/>
        <lane id="from_east_1" index="1" speed="13.89" length="42.80" width="3.20" shape="50.00,101.60 48.05,101.60 46.11,101.60 44.16,101.60 42.22,101.60 40.27,101.60 38.33,101.60 36.38,101.60 34.44,101.60 32.49,101.60 30.55,101.60 28.60,101.60 26.66,101.60 24.71,101.60 22.76,101.60 20.82,101.60 18.87,101.60 16.93,101.60 14.98,101.60 13.04,101.60 11.09,101.60 9.14,101.60 7.20,101.60"/>
    </edge>
    <edge id="from_north" from="from_north.start" to="centre" priority="1" spreadType="center" shape="-1.60,140.00 -1.60,138.03 -1.60,136.05 -1.60,134.08 -1.60,132.11 -1.60,130.13 -1.60,128.16 -1.60,126.19 -1.60,124.21 -1.60,122.24 -1.60,120.27 -1.60,118.29 -1.60,116.32 -1.60,114.35 -1.60,112.37 -1.60,110.40">
        <lane id="from_north_0" index="0" speed="13.89" length="29.60" width="3.20" shape="-1.60,140.00 -1.60,138.03 -1.60,136.05 -1.60,134.08 -1.60,132.11 -1.60,130.13 -1.60,128.16 -1.60,126.19 -1.60,124.21 -1.60,122.24 -1.60,120.27 -1.60,118.29 -1.60,116.32 -1.60,114.35 -1.60,112.37 -1.60,110.40"/>
    </edge>
    <edge id="from_south" from="from_south.start" to="centre" priority="1" spreadType="center" shape="1.60,60.00 1.60,61.97 1.60,63.95 1.60,65.92 1.60,67.89 1.60,69.87 1.60,71.84 1.60,73.81 1.60,75.79 1.60,77.76 1.60,79.73 1.60,81.71 1.60,83.68 1.60,85.65 1.60,87.63 1.60,89.60">
        <lane id="from_south_0" index="0" speed="13.89" length="29.60" width="3.20" shape="1.60,60.00 1.60,61.97 1.60,63.95 1.60,65.92 1.60,67.89 1.60,69.87 1.60,71.84 1.60,73.81 1.60,75.79 1.60,77.76 1.60,79.73 1.60,81.71 1.60,83.68 1.60,85.65 1.60,87.63 1.60,89.60"/>
    </edge>
    <edge id="from_west" from="from_west.start" to="centre" priority="2" spreadType="center" shape="-50.00,96.80 -48.05,96.80 -46.11,96.80 -44.16,96.80 -42.22,96.80 -40.27,96.80 -38.33,96.80 -36.38,96.80 -34.44,96.80 -32.49,96.80 -30.55,96.80 -28.60,96.80 -26.66,96.80 -24.71,96.80 -22.76,96.80 -20.82,96.80 -18.87,96.80 -16.93,96.80 -14.98,96.80 -13.04,96.80 -11.09,96.80 -9.14,96.80 -7.20,96.80">
        <lane id="from_west_0" index="0" speed="13.89" length="42.80" width="3.20" shape="-50.00,95.20 -48.05,95.20 -46.11,95.20 -44.16,95.20 -42.22,95.20 -40.27,95.20 -38.33,95.20 -36.38,95.20 -34.44,95.20 -32.49,95.20 -30.55,95.20 -28.60,95.20 -26.66,95.20 -24.71,95.20 -22.76,95.20 -20.82,95.20 -18.87,95.20 -16.93,95.20 -14.98,95.20 -13.04,95.20 -11.09,95.20 -9.14,95.20 -7.20,95.20"/>
        <lane id="from_west_1" index="1" speed="13.89" length="42.80" width="3.20" shape="-50.00,98.40 -48.05,98.40 -46.11,98.40 -44.16,98.40 -42.22,98.40 -40.27,98.40 -38.33,98.40 -36.38,98.40 -34.44,98.40 -32.49,98.40 -30.55,98.40 -28.60,98.40 -26.66,98.40 -24.71,98.40 -22.76,98.40 -20.82,98.40 -18.87,98.40 -16.93,98.40 -14.98,98.40 -13.04,98.40 -11.09,98.40 -9.14,98.40 -7.20,98.40"/>
    </edge>
    <edge id="to_east" from="centre" to="to_east.end" priority="1" spreadType="center" shape="7.20,96.80 9.14,96.80 11.09,96.80 13.04,96.80 14.98,96.80 16.93,96.80 18.87,96.80 20.82,96.80 22.76,96.80 24.71,96.80 26.66,96.80 28.60,96.80 30.55,96.80 32.49,96.80 34.44,96.80 36.38,96.80 38.33,96.80 40.27,96.80 42.22,96.80 44.16,96.80 46.11,96.80 48.05,96.80 50.00,96.80">
        <lane id="to_east_0" index="0" speed="13.89" length="42.80" width="3.20" shape="7.20,95.20 9.14,95.20 11.09,95.20 13.04,95.20 14.98,95.20 16.93,95.20 18.87,95.20 20.82,95.20 22.76,95.20 24.71,95.20 26.66,95.20 28.60,95.20 30.55,95.20 32.49,95.20 34.44,95.20 36.38,95.20 38.33,95.20 40.27,95.20 42.22,95.20 44.16,95.20 46.11,95.20 48.05,95.20 50.00,95.20"/>
        <lane id="to_east_1" index="1" speed="13.89" length="42.80" width="3.20" shape="7.20,98.40 9.14,98.40 11.09,98.40 13.04,98.40 14.98,98.40 16.93,98.40 18.87,98.40 20.82,98.40 22.76,98.40 24.71,98.40 26.66,98.40 28.60,98.40 30.55,98.40 32.49,98.40 34.44,98.40 36.38,98.40 38.33,98.40 40.27,98.40 42.22,98.40 44.16,98.40 46.11,98.40 48.05,98.40 50.00,98.40"/>
    </edge>
    <edge id="to_north" from="centre" to="to_north.end" priority="1" spreadType="center" shape="1.60,110.40 1.60,112.37 1.60,114.35 1.60,116.32 1.60,118.29 1.60,120.27 1.60,122.24 1.60,124.21 1.60,126.19 1.60,128.16 1.60,130.13 1.60,132.11 1.60,134.08 1.60,136.05 1.60,138.03 1.60,140.00">
        <lane id="to_north_0" index="0" speed="13.89" length="29.60" width="3.20" shape="1.60,110.40 1.60,112.37 1.60,114.35 1.60,116.32 1.60,118.29 1.60,120.27 1.60,122.24 1.60,124.21 1.60,126.19 1.60,128.16 1.60,130.13 1.60,132.11 1.60,134.08 1.60,136.05 1.60,138.03 1.60,140.00"/>
    </edge>
    <edge id="to_south" from="centre" to="to_south.end" priority="1" spreadType="center" shape="-1.60,89.60 -1.60,87.63 -1.60,85.65 -1.60,83.68 -1.60,81.71 -1.60,79.73 -1.60,77.76 -1.60,75.79 -1.60,73.81 -1.60,71.84 -1.60,69.87 -1.60,67.89 -1.60,65.92 -1.60,63.95 -1.60,61.97 -1.60,60.00">
        <lane id="to_south_0" index="0" speed="13.89" length="29.60" width="3.20" shape="-1.60,89.60 -1.60,87.63 -1.60,85.65 -1.60,83.68 -1.60,81.71 -1.60,79.73 -1.60,77.76 -1.60,75.79 -1.60,73.81 -1.60,71.84 -1.60,69.87 -1.60,67.89 -1.60,65.92 -1.60,63.95 -1.60,61.97 -1.60,60.00"/>
    </edge>
    <edge id="to_west" from="centre" to="to_west.end" priority="1" spreadType="center" shape="-7.20,103.20 -9.14,103.20 -11.09,103.20 -13.04,103.20 -14.98,103.20 -16.93,103.20 -18.87,103.20 -20.82,103.20 -22.76,103.20 -24.71,103.20 -26.66,103.20 -28.60,103.20 -30.55,103.20 -32.49,103.20 -34.44,103.20 -36.38,103.20 -38.33,103.20 -40.27,103.20 -42.22,103.20 -44.16,103.20 -46.11,103.20 -48.05,103.20 -50.00,103.20">
        <lane id="to_west_0" index="0" speed="13.89" length="42.80" width="3.20" shape="-7.20,104.80 -9.14,104.80 -11.09,104.80 -13.04,104.80 -14.98,104.80 -16.93,104.80 -18.87,104.80 -20.82,104.80 -22.76,104.80 -24.71,104.80 -26.66,104.80 -28.60,104.80 -30.55,104.80 -32.49,104.80 -34.44,104.80 -36.38,104.80 -38.33,104.80 -40.27,104.80 -42.22,104.80 -44.16,104.80 -46.11,104.80 -48.05,104.80 -50.00,104.80"/>
        <lane id="to_west_1" index="1" speed="13.89" length="42.80" width="3.20" shape="-7.20,101.60 -9.14,101.60 -11.09,101.60 -13.04,101.60 -14.98,101.60 -16.93,101.60 -18.87,101.60 -20.82,101.60 -22.76,101.60 -24.71,101.60 -26.66,101.60 -28.60,101.60 -30.55,101.60 -32.49,101.60 -34.44,101.60 -36.38,101.60 -38.33,101.60 -40.27,101.60 -42.22,101.60 -44.16,101.60 -46.11,101.60 -48.05,101.60 -50.00,101.60"/>
    </edge>

    <junction id="centre" type="priority" x="0.00" y="100.00" incLanes="from_north_0 from_east_0 from_east_1 from_south_0 from_west_0 from_west_1" intLanes=":centre_0_0 :centre_1_0 :centre_2_0 :centre_3_0 :centre_4_0 :centre_4_1 :centre_14_0 :centre_7_0 :centre_8_0 :centre_9_0 :centre_10_0 :centre_11_0 :centre_11_1 :centre_15_0" shape="-3.20,110.40 3.20,110.40 3.64,108.18 4.20,107.40 4.98,106.84 5.98,106.51 7.20,106.40 7.20,93.60 4.98,93.16 4.20,92.60 3.64,91.82 3.31,90.82 3.20,89.60 -3.20,89.60 -3.64,91.82 -4.20,92.60 -4.98,93.16 -5.98,93.49 -7.20,93.60 -7.20,106.40 -4.98,106.84 -4.20,107.40 -3.64,108.18 -3.31,109.18">
        <request index="0"  response="00000000110000" foes="00000000110000" cont="0"/>
        <request index="1"  response="11110001110000" foes="11111001110000" cont="0"/>
        <request index="2"  response="11100101110000" foes="11100101110000" cont="0"/>
        <request index="3"  response="00000000000000" foes="10000100000000" cont="0"/>
        <request index="4"  response="00000000000000" foes="10001100000111" cont="0"/>
        <request index="5"  response="00000000000000" foes="10001100000111" cont="0"/>
        <request index="6"  response="01110000000000" foes="01111100000110" cont="1"/>
        <request index="7"  response="01100000000000" foes="01100000000000" cont="0"/>
        <request index="8"  response="11100001111000" foes="11100001111100" cont="0"/>
        <request index="9"  response="11100001110010" foes="11100001110010" cont="0"/>
        <request index="10" response="00000000000000" foes="00000001000010" cont="0"/>
        <request index="11" response="00000000000000" foes="00001111000110" cont="0"/>
        <request index="12" response="00000000000000" foes="00001111000110" cont="0"/>
        <request index="13" response="00000000111000" foes="00001100111110" cont="1"/>
    </junction>
    <junction id="from_east.start" type="dead_end" x="50.00" y="103.20" incLanes="" intLanes="" shape="50.00,100.00 50.00,106.40"/>
    <junction id="from_north.start" type="dead_end" x="-1.60" y="140.00" incLanes="" intLanes="" shape="0.00,140.00 -3.20,140.00"/>
    <junction id="from_south.start" type="dead_end" x="1.60" y="60.00" incLanes="" intLanes="" shape="0.00,60.00 3.20,60.00"/>
    <junction id="from_west.start" type="dead_end" x="-50.00" y="96.80" incLanes="" intLanes="" shape="-50.00,100.00 -50.00,93.60"/>
    <junction id="to_east.end" type="dead_end" x="50.00" y="96.80" incLanes="to_east_0 to_east_1" intLanes="" shape="50.00,93.60 50.00,100.00"/>
    <junction id="to_north.end" type="dead_end" x="1.60" y="140.00" incLanes="to_north_0" intLanes="" shape="3.20,140.00 0.00,140.00"/>
    <junction id="to_south.end" type="dead_end" x="-1.60" y="60.00" incLanes="to_south_0" intLanes="" shape="-3.20,60.00 0.00,60.00"/>
    <junction id="to_west.end" type="dead_end" x="-50.00" y="103.20" incLanes="to_west_0 to_west_1" intLanes="" shape="-50.00,106.40 -50.00,100.00"/>

    <junction id=":centre_14_0" type="internal" x="3.56" y="100.89" incLanes=":centre_6_0 from_west_0 from_west_1" intLanes=":centre_1_0 :centre_2_0 :centre_8_0 :centre_9_0 :centre_10_0 :centre_11_0 :centre_11_1"/>
    <junction id=":centre_15_0" type="internal" x="-3.56" y="99.11" incLanes=":centre_13_0 from_east_0 from_east_1" intLanes=":centre_1_0 :centre_2_0 :centre_3_0 :centre_4_0 :centre_4_1 :centre_8_0 :centre_9_0"/>

    <connection from="from_east" to="to_north" fromLane="0" toLane="0" via=":centre_3_0" dir="r" state="M"/>
    <connection from="from_east" to="to_west" fromLane="0" toLane="0" via=":centre_4_0" dir="s" state="M"/>
    <connection from="from_east" to="to_west" fromLane="1" toLane="1" via=":centre_4_1" dir="s" state="M"/>
    <connection from="from_east" to="to_south" fromLane="1" toLane="0" via=":centre_6_0" dir="l" state="m"/>
    <connection from="from_north" to="to_west" fromLane="0" toLane="0" via=":centre_0_0" dir="r" state="m"/>
    <connection from="from_north" to="to_south" fromLane="0" toLane="0" via=":centre_1_0" dir="s" state="m"/>
    <connection from="from_north" to="to_east" fromLane="0" toLane="1" via=":centre_2_0" dir="l" state="m"/>
    <connection from="from_south" to="to_east" fromLane="0" toLane="0" via=":centre_7_0" dir="r" state="m"/>
    <connection from="from_south" to="to_north" fromLane="0" toLane="0" via=":centre_8_0" dir="s" state="m"/>
    <connection from="from_south" to="to_west" fromLane="0" toLane="1" via=":centre_9_0" dir="l" state="m"/>
    <connection from="from_west" to="to_south" fromLane="0" toLane="0" via=":centre_10_0" dir="r" state="M"/>
    <connection from="from_west" to="to_east" fromLane="0" toLane="0" via=":centre_11_0" dir="s" state="M"/>
    <connection from="from_west" to="to_east" fromLane="1" toLane="1" via=":centre_11_1" dir="s" state="M"/>
    <connection from="from_west" to="to_north" fromLane="1" toLane="0" via=":centre_13_0" dir="l" state="m"/>

    <connection from=":centre_0" to="to_west" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":centre_1" to="to_south" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":centre_2" to="to_east" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":centre_3" to="to_north" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":centre_4" to="to_west" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":centre_4" to="to_west" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":centre_6" to="to_south" fromLane="0" toLane="0" via=":centre_14_0" dir="l" state="m"/>
    <connection from=":centre_14" to="to_south" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":centre_7" to="to_east" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":centre_8" to="to_north" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":centre_9" to="to_west" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":centre_10" to="to_south" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":centre_11" to="to_east" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":centre_11" to="to_east" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":centre_13" to="to_north" fromLane="0" toLane="0" via=":centre_15_0" dir="l" state="m"/>
    <connection from=":centre_15" to="to_north" fromLane="0" toLane="0" dir="l" state="M"/>

</net>
