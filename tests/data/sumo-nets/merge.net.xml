<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-24 11:10:09 by Eclipse SUMO netconvert Version 1.15.0
<configuration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="exp/merge/merge.nod.xml"/>
        <edge-files value="exp/merge/merge.edg.xml"/>
        <connection-files value="exp/merge/merge.con.xml"/>
    </input>

    <output>
        <output-file value="exp/merge/merge.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="39.23,75.98,236.67,100.00" origBoundary="39.23,75.98,236.67,100.00" projParameter="!"/>

    <edge id=":accel.start_0" function="internal">
        <lane id=":accel.start_0_0" index="0" speed="13.89" length="2.98" width="3.20" shape="94.51,93.48 97.49,93.51"/>
    </edge>
    <edge id=":main_down.start_0" function="internal">
        <lane id=":main_down.start_0_0" index="0" speed="13.89" length="8.00" width="3.20" shape="162.33,96.80 170.33,96.80"/>
        <lane id=":main_down.start_0_1" index="1" speed="13.89" length="8.00" width="3.20" shape="162.33,100.00 170.33,100.00"/>
        <lane id=":main_down.start_0_2" index="2" speed="13.89" length="8.00" width="3.20" shape="162.33,103.20 170.33,103.20"/>
    </edge>
    <edge id=":main_down.start_3" function="internal">
        <lane id=":main_down.start_3_0" index="0" speed="13.89" length="11.09" width="3.20" shape="162.33,93.51 164.80,94.02 166.33,95.16 167.86,96.29 170.33,96.80"/>
        <lane id=":main_down.start_3_1" index="1" speed="13.89" length="11.09" width="3.20" shape="162.33,93.51 164.97,94.52 166.27,96.75 167.61,98.99 170.33,100.00"/>
        <lane id=":main_down.start_3_2" index="2" speed="13.89" length="11.09" width="3.20" shape="162.33,93.51 164.81,95.02 165.85,98.36 167.13,101.69 170.33,103.20"/>
    </edge>
    <edge id=":main_merge.start_0" function="internal">
        <lane id=":main_merge.start_0_0" index="0" speed="13.89" length="0.10" width="3.20" shape="96.00,96.80 96.00,96.80"/>
        <lane id=":main_merge.start_0_1" index="1" speed="13.89" length="0.10" width="3.20" shape="96.00,100.00 96.00,100.00"/>
        <lane id=":main_merge.start_0_2" index="2" speed="13.89" length="0.10" width="3.20" shape="96.00,103.20 96.00,103.20"/>
    </edge>

    <edge id="accel" from="accel.start" to="main_down.start" priority="1" spreadType="center" shape="96.00,93.51 97.95,93.51 99.91,93.51 101.86,93.51 103.81,93.51 105.77,93.51 107.72,93.51 109.67,93.51 111.63,93.51 113.58,93.51 115.54,93.51 117.49,93.51 119.44,93.51 121.40,93.51 123.35,93.51 125.30,93.51 127.26,93.51 129.21,93.51 131.16,93.51 133.12,93.51 135.07,93.51 137.03,93.51 138.98,93.51 140.93,93.51 142.89,93.51 144.84,93.51 146.79,93.51 148.75,93.51 150.70,93.51 152.66,93.51 154.61,93.51 156.56,93.51 158.52,93.51 160.47,93.51 162.42,93.51 164.38,93.51 166.33,93.51">
        <lane id="accel_0" index="0" speed="13.89" length="64.84" width="3.20" shape="97.49,93.51 97.95,93.51 99.91,93.51 101.86,93.51 103.81,93.51 105.77,93.51 107.72,93.51 109.67,93.51 111.63,93.51 113.58,93.51 115.54,93.51 117.49,93.51 119.44,93.51 121.40,93.51 123.35,93.51 125.30,93.51 127.26,93.51 129.21,93.51 131.16,93.51 133.12,93.51 135.07,93.51 137.03,93.51 138.98,93.51 140.93,93.51 142.89,93.51 144.84,93.51 146.79,93.51 148.75,93.51 150.70,93.51 152.66,93.51 154.61,93.51 156.56,93.51 158.52,93.51 160.47,93.51 162.33,93.51"/>
    </edge>
    <edge id="main_down" from="main_down.start" to="main_down.end" priority="1" spreadType="center" shape="166.33,100.00 168.28,100.00 170.24,100.00 172.19,100.00 174.15,100.00 176.10,100.00 178.05,100.00 180.01,100.00 181.96,100.00 183.91,100.00 185.87,100.00 187.82,100.00 189.78,100.00 191.73,100.00 193.68,100.00 195.64,100.00 197.59,100.00 199.55,100.00 201.50,100.00 203.45,100.00 205.41,100.00 207.36,100.00 209.32,100.00 211.27,100.00 213.22,100.00 215.18,100.00 217.13,100.00 219.09,100.00 221.04,100.00 222.99,100.00 224.95,100.00 226.90,100.00 228.85,100.00 230.81,100.00 232.76,100.00 234.72,100.00 236.67,100.00">
        <lane id="main_down_0" index="0" speed="13.89" length="66.34" width="3.20" shape="170.33,96.80 172.19,96.80 174.15,96.80 176.10,96.80 178.05,96.80 180.01,96.80 181.96,96.80 183.91,96.80 185.87,96.80 187.82,96.80 189.78,96.80 191.73,96.80 193.68,96.80 195.64,96.80 197.59,96.80 199.55,96.80 201.50,96.80 203.45,96.80 205.41,96.80 207.36,96.80 209.32,96.80 211.27,96.80 213.22,96.80 215.18,96.80 217.13,96.80 219.09,96.80 221.04,96.80 222.99,96.80 224.95,96.80 226.90,96.80 228.85,96.80 230.81,96.80 232.76,96.80 234.72,96.80 236.67,96.80"/>
        <lane id="main_down_1" index="1" speed="13.89" length="66.34" width="3.20" shape="170.33,100.00 172.19,100.00 174.15,100.00 176.10,100.00 178.05,100.00 180.01,100.00 181.96,100.00 183.91,100.00 185.87,100.00 187.82,100.00 189.78,100.00 191.73,100.00 193.68,100.00 195.64,100.00 197.59,100.00 199.55,100.00 201.50,100.00 203.45,100.00 205.41,100.00 207.36,100.00 209.32,100.00 211.27,100.00 213.22,100.00 215.18,100.00 217.13,100.00 219.09,100.00 221.04,100.00 222.99,100.00 224.95,100.00 226.90,100.00 228.85,100.00 230.81,100.00 232.76,100.00 234.72,100.00 236.67,100.00"/>
        <lane id="main_down_2" index="2" speed="13.89" length="66.34" width="3.20" shape="170.33,103.20 172.19,103.20 174.15,103.20 176.10,103.20 178.05,103.20 180.01,103.20 181.96,103.20 183.91,103.20 185.87,103.20 187.82,103.20 189.78,103.20 191.73,103.20 193.68,103.20 195.64,103.20 197.59,103.20 199.55,103.20 201.50,103.20 203.45,103.20 205.41,103.20 207.36,103.20 209.32,103.20 211.27,103.20 213.22,103.20 215.18,103.20 217.13,103.20 219.09,103.20 221.04,103.20 222.99,103.20 224.95,103.20 226.90,103.20 228.85,103.20 230.81,103.20 232.76,103.20 234.72,103.20 236.67,103.20"/>
    </edge>
    <edge id="main_merge" from="main_merge.start" to="main_down.start" priority="1" spreadType="center" shape="96.00,100.00 97.95,100.00 99.91,100.00 101.86,100.00 103.81,100.00 105.77,100.00 107.72,100.00 109.67,100.00 111.63,100.00 113.58,100.00 115.54,100.00 117.49,100.00 119.44,100.00 121.40,100.00 123.35,100.00 125.30,100.00 127.26,100.00 129.21,100.00 131.16,100.00 133.12,100.00 135.07,100.00 137.03,100.00 138.98,100.00 140.93,100.00 142.89,100.00 144.84,100.00 146.79,100.00 148.75,100.00 150.70,100.00 152.66,100.00 154.61,100.00 156.56,100.00 158.52,100.00 160.47,100.00 162.42,100.00 164.38,100.00 166.33,100.00">
        <lane id="main_merge_0" index="0" speed="13.89" length="66.33" width="3.20" shape="96.00,96.80 97.95,96.80 99.91,96.80 101.86,96.80 103.81,96.80 105.77,96.80 107.72,96.80 109.67,96.80 111.63,96.80 113.58,96.80 115.54,96.80 117.49,96.80 119.44,96.80 121.40,96.80 123.35,96.80 125.30,96.80 127.26,96.80 129.21,96.80 131.16,96.80 133.12,96.80 135.07,96.80 137.03,96.80 138.98,96.80 140.93,96.80 142.89,96.80 144.84,96.80 146.79,96.80 148.75,96.80 150.70,96.80 152.66,96.80 154.61,96.80 156.56,96.80 158.52,96.80 160.47,96.80 162.33,96.80"/>
        <lane id="main_merge_1" index="1" speed="13.89" length="66.33" width="3.20" shape="96.00,100.00 97.95,100.00 99.91,100.00 101.86,100.00 103.81,100.00 105.77,100.00 107.72,100.00 109.67,100.00 111.63,100.00 113.58,100.00 115.54,100.00 117.49,100.00 119.44,100.00 121.40,100.00 123.35,100.00 125.30,100.00 127.26,100.00 129.21,100.00 131.16,100.00 133.12,100.00 135.07,100.00 137.03,100.00 138.98,100.00 140.93,100.00 142.89,100.00 144.84,100.00 146.79,100.00 148.75,100.00 150.70,100.00 152.66,100.00 154.61,100.00 156.56,100.00 158.52,100.00 160.47,100.00 162.33,100.00"/>
        <lane id="main_merge_2" index="2" speed="13.89" length="66.33" width="3.20" shape="96.00,103.20 97.95,103.20 99.91,103.20 101.86,103.20 103.81,103.20 105.77,103.20 107.72,103.20 109.67,103.20 111.63,103.20 113.58,103.20 115.54,103.20 117.49,103.20 119.44,103.20 121.40,103.20 123.35,103.20 125.30,103.20 127.26,103.20 129.21,103.20 131.16,103.20 133.12,103.20 135.07,103.20 137.03,103.20 138.98,103.20 140.93,103.20 142.89,103.20 144.84,103.20 146.79,103.20 148.75,103.20 150.70,103.20 152.66,103.20 154.61,103.20 156.56,103.20 158.52,103.20 160.47,103.20 162.33,103.20"/>
    </edge>
    <edge id="main_up" from="main_up.start" to="main_merge.start" priority="1" spreadType="center" shape="42.35,100.00 44.34,100.00 46.32,100.00 48.31,100.00 50.30,100.00 52.28,100.00 54.27,100.00 56.26,100.00 58.25,100.00 60.23,100.00 62.22,100.00 64.21,100.00 66.19,100.00 68.18,100.00 70.17,100.00 72.16,100.00 74.14,100.00 76.13,100.00 78.12,100.00 80.10,100.00 82.09,100.00 84.08,100.00 86.06,100.00 88.05,100.00 90.04,100.00 92.03,100.00 94.01,100.00 96.00,100.00">
        <lane id="main_up_0" index="0" speed="13.89" length="53.65" width="3.20" shape="42.35,96.80 44.34,96.80 46.32,96.80 48.31,96.80 50.30,96.80 52.28,96.80 54.27,96.80 56.26,96.80 58.25,96.80 60.23,96.80 62.22,96.80 64.21,96.80 66.19,96.80 68.18,96.80 70.17,96.80 72.16,96.80 74.14,96.80 76.13,96.80 78.12,96.80 80.10,96.80 82.09,96.80 84.08,96.80 86.06,96.80 88.05,96.80 90.04,96.80 92.03,96.80 94.01,96.80 96.00,96.80"/>
        <lane id="main_up_1" index="1" speed="13.89" length="53.65" width="3.20" shape="42.35,100.00 44.34,100.00 46.32,100.00 48.31,100.00 50.30,100.00 52.28,100.00 54.27,100.00 56.26,100.00 58.25,100.00 60.23,100.00 62.22,100.00 64.21,100.00 66.19,100.00 68.18,100.00 70.17,100.00 72.16,100.00 74.14,100.00 76.13,100.00 78.12,100.00 80.10,100.00 82.09,100.00 84.08,100.00 86.06,100.00 88.05,100.00 90.04,100.00 92.03,100.00 94.01,100.00 96.00,100.00"/>
        <lane id="main_up_2" index="2" speed="13.89" length="53.65" width="3.20" shape="42.35,103.20 44.34,103.20 46.32,103.20 48.31,103.20 50.30,103.20 52.28,103.20 54.27,103.20 56.26,103.20 58.25,103.20 60.23,103.20 62.22,103.20 64.21,103.20 66.19,103.20 68.18,103.20 70.17,103.20 72.16,103.20 74.14,103.20 76.13,103.20 78.12,103.20 80.10,103.20 82.09,103.20 84.08,103.20 86.06,103.20 88.05,103.20 90.04,103.20 92.03,103.20 94.01,103.20 96.00,103.20"/>
    </edge>
    <edge id="ramp" from="ramp.start" to="accel.start" priority="1" spreadType="center" shape="39.23,75.98 41.05,76.78 42.88,77.58 44.71,78.36 46.55,79.13 48.39,79.90 50.23,80.65 52.08,81.39 53.93,82.11 55.79,82.83 57.65,83.54 59.52,84.24 61.39,84.92 63.26,85.60 65.14,86.26 67.02,86.91 68.91,87.55 70.80,88.18 72.69,88.80 74.59,89.41 76.49,90.00 78.39,90.59 80.30,91.16 82.22,91.71 84.15,92.18 86.10,92.59 88.06,92.92 90.04,93.18 92.02,93.36 94.01,93.47 96.00,93.51">
        <lane id="ramp_0" index="0" speed="13.89" length="58.26" width="4.00" shape="39.23,75.98 41.05,76.78 42.88,77.58 44.71,78.36 46.55,79.13 48.39,79.90 50.23,80.65 52.08,81.39 53.93,82.11 55.79,82.83 57.65,83.54 59.52,84.24 61.39,84.92 63.26,85.60 65.14,86.26 67.02,86.91 68.91,87.55 70.80,88.18 72.69,88.80 74.59,89.41 76.49,90.00 78.39,90.59 80.30,91.16 82.22,91.71 84.15,92.18 86.10,92.59 88.06,92.92 90.04,93.18 92.02,93.36 94.01,93.47 94.51,93.48"/>
    </edge>

    <junction id="accel.start" type="priority" x="96.00" y="93.51" incLanes="ramp_0" intLanes=":accel.start_0_0" shape="97.49,95.11 97.49,91.91 96.40,91.81 96.02,91.71 95.64,91.61 95.18,91.52 94.55,91.48 94.47,95.48 95.59,95.40 95.98,95.31 96.37,95.21 96.85,95.14">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="main_down.end" type="dead_end" x="236.67" y="100.00" incLanes="main_down_0 main_down_1 main_down_2" intLanes="" shape="236.67,95.20 236.67,104.80"/>
    <junction id="main_down.start" type="priority" x="166.33" y="100.00" incLanes="main_merge_0 main_merge_1 main_merge_2 accel_0" intLanes=":main_down.start_0_0 :main_down.start_0_1 :main_down.start_0_2 :main_down.start_3_0 :main_down.start_3_1 :main_down.start_3_2" shape="170.33,104.80 170.33,95.20 167.27,94.35 165.39,92.76 164.18,92.15 162.33,91.91 162.33,104.80">
        <request index="0" response="000000" foes="111000" cont="0"/>
        <request index="1" response="000000" foes="111000" cont="0"/>
        <request index="2" response="000000" foes="111000" cont="0"/>
        <request index="3" response="000111" foes="000111" cont="0"/>
        <request index="4" response="000111" foes="000111" cont="0"/>
        <request index="5" response="000111" foes="000111" cont="0"/>
    </junction>
    <junction id="main_merge.start" type="priority" x="96.00" y="100.00" incLanes="main_up_0 main_up_1 main_up_2" intLanes=":main_merge.start_0_0 :main_merge.start_0_1 :main_merge.start_0_2" shape="96.00,104.80 96.00,95.20 96.00,104.80">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="main_up.start" type="dead_end" x="42.35" y="100.00" incLanes="" intLanes="" shape="42.35,104.80 42.35,95.20"/>
    <junction id="ramp.start" type="dead_end" x="39.23" y="75.98" incLanes="" intLanes="" shape="38.42,77.81 40.04,74.15"/>

    <connection from="accel" to="main_down" fromLane="0" toLane="0" via=":main_down.start_3_0" dir="s" state="m"/>
    <connection from="accel" to="main_down" fromLane="0" toLane="1" via=":main_down.start_3_1" dir="s" state="m"/>
    <connection from="accel" to="main_down" fromLane="0" toLane="2" via=":main_down.start_3_2" dir="s" state="m"/>
    <connection from="main_merge" to="main_down" fromLane="0" toLane="0" via=":main_down.start_0_0" dir="s" state="M"/>
    <connection from="main_merge" to="main_down" fromLane="1" toLane="1" via=":main_down.start_0_1" dir="s" state="M"/>
    <connection from="main_merge" to="main_down" fromLane="2" toLane="2" via=":main_down.start_0_2" dir="s" state="M"/>
    <connection from="main_up" to="main_merge" fromLane="0" toLane="0" via=":main_merge.start_0_0" dir="s" state="M"/>
    <connection from="main_up" to="main_merge" fromLane="1" toLane="1" via=":main_merge.start_0_1" dir="s" state="M"/>
    <connection from="main_up" to="main_merge" fromLane="2" toLane="2" via=":main_merge.start_0_2" dir="s" state="M"/>
    <connection from="ramp" to="accel" fromLane="0" toLane="0" via=":accel.start_0_0" dir="s" state="M"/>

    <connection from=":accel.start_0" to="accel" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":main_down.start_0" to="main_down" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":main_down.start_0" to="main_down" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":main_down.start_0" to="main_down" fromLane="2" toLane="2" dir="s" state="M"/>
    <connection from=":main_down.start_3" to="main_down" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":main_down.start_3" to="main_down" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":main_down.start_3" to="main_down" fromLane="2" toLane="2" dir="s" state="M"/>
    <connection from=":main_merge.start_0" to="main_merge" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":main_merge.start_0" to="main_merge" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":main_merge.start_0" to="main_merge" fromLane="2" toLane="2" dir="s" state="M"/>

</net>
