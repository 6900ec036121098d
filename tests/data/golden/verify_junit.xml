<?xml version="1.0" encoding="UTF-8"?>
<testsuites name="celldesign verify" tests="98" skipped="2" failures="3" errors="0">
    <testsuite name="cell.toml" tests="51" skipped="1" errors="0" failures="0">
        <testcase name="simulation:certification" classname="cell.toml">
            <skipped message="skipped: simulation not run (--no-sim)"/>
        </testcase>
        <testcase name="layout:fixtures" classname="cell.toml">
            <system-out>no fixtures overlap; smallest gap 0.615 m, between bin &apos;green&apos; and obstacle &apos;gantry_post_left&apos; (bin:green/floor / obstacle:gantry_post_left)</system-out>
        </testcase>
        <testcase name="layout:robot mounting" classname="cell.toml">
            <system-out>robot mounting: the closest pair no configuration changes is shoulder ↔ the floor, 0.038 m ≥ 0.010 m (checked once, left out of the targets&apos; clearance)</system-out>
        </testcase>
        <testcase name="seed:seed &apos;blue&apos;" classname="cell.toml">
            <system-out>seed &apos;blue&apos; converges in 21 iterations onto branch R-U-N, the branch of the nearest analytic solution</system-out>
        </testcase>
        <testcase name="seed:seed &apos;green&apos;" classname="cell.toml">
            <system-out>seed &apos;green&apos; converges in 19 iterations onto branch R-U-N, the branch of the nearest analytic solution</system-out>
        </testcase>
        <testcase name="seed:seed &apos;pick&apos;" classname="cell.toml">
            <system-out>seed &apos;pick&apos; converges in 20 iterations onto branch R-U-N, the branch of the nearest analytic solution</system-out>
        </testcase>
        <testcase name="seed:seed &apos;red&apos;" classname="cell.toml">
            <system-out>seed &apos;red&apos; converges in 21 iterations onto branch R-U-N, the branch of the nearest analytic solution</system-out>
        </testcase>
        <testcase name="reach:home" classname="cell.toml">
            <system-out>home configuration reachable</system-out>
        </testcase>
        <testcase name="margins:home" classname="cell.toml">
            <system-out>home configuration: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:pick/approach" classname="cell.toml">
            <system-out>pick approach/retreat pose reachable on branch R-U-N at all 9 poses of the pick region</system-out>
        </testcase>
        <testcase name="margins:pick/approach" classname="cell.toml">
            <system-out>pick approach/retreat pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:pick" classname="cell.toml">
            <system-out>pick pose reachable on branch R-U-N at all 9 poses of the pick region</system-out>
        </testcase>
        <testcase name="margins:pick" classname="cell.toml">
            <system-out>pick pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:red/approach" classname="cell.toml">
            <system-out>bin &apos;red&apos;: drop approach/retreat pose reachable on branch R-U-N</system-out>
        </testcase>
        <testcase name="margins:bin:red/approach" classname="cell.toml">
            <system-out>bin &apos;red&apos;: drop approach/retreat pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:red/drop" classname="cell.toml">
            <system-out>bin &apos;red&apos;: drop pose reachable on branch R-U-N</system-out>
        </testcase>
        <testcase name="margins:bin:red/drop" classname="cell.toml">
            <system-out>bin &apos;red&apos;: drop pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:blue/approach" classname="cell.toml">
            <system-out>bin &apos;blue&apos;: drop approach/retreat pose reachable on branch R-U-N</system-out>
        </testcase>
        <testcase name="margins:bin:blue/approach" classname="cell.toml">
            <system-out>bin &apos;blue&apos;: drop approach/retreat pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:blue/drop" classname="cell.toml">
            <system-out>bin &apos;blue&apos;: drop pose reachable on branch R-U-N</system-out>
        </testcase>
        <testcase name="margins:bin:blue/drop" classname="cell.toml">
            <system-out>bin &apos;blue&apos;: drop pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:green/approach" classname="cell.toml">
            <system-out>bin &apos;green&apos;: drop approach/retreat pose reachable on branch R-U-N</system-out>
        </testcase>
        <testcase name="margins:bin:green/approach" classname="cell.toml">
            <system-out>bin &apos;green&apos;: drop approach/retreat pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:green/drop" classname="cell.toml">
            <system-out>bin &apos;green&apos;: drop pose reachable on branch R-U-N</system-out>
        </testcase>
        <testcase name="margins:bin:green/drop" classname="cell.toml">
            <system-out>bin &apos;green&apos;: drop pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="branch:cycle" classname="cell.toml">
            <system-out>branch R-U-N (the branch the cell&apos;s IK seeds converge to) serves the pick and all 3 drops without a wrist flip; joints 2–5 change by at most 38° between the pick and a drop</system-out>
        </testcase>
        <testcase name="motion:home -&gt; pick/approach" classname="cell.toml">
            <system-out>move home -&gt; pick/approach: direct, collision-free, clearance ≥ 0.050 m; 1.93 s, slowest joint 1 (speed-limited), 1544 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick/approach -&gt; pick" classname="cell.toml">
            <system-out>move pick/approach -&gt; pick: direct, collision-free, clearance ≥ 0.051 m; 0.42 s, slowest joint 4 (acceleration-limited), 33 checks ≤ 0.0098 m apart</system-out>
        </testcase>
        <testcase name="motion:pick -&gt; pick/approach" classname="cell.toml">
            <system-out>move pick -&gt; pick/approach: carrying the part, direct, collision-free, clearance ≥ 0.012 m; 0.42 s, slowest joint 4 (acceleration-limited), 85 checks ≤ 0.0099 m apart</system-out>
        </testcase>
        <testcase name="motion:pick/approach -&gt; bin:red/drop" classname="cell.toml">
            <system-out>move pick/approach -&gt; bin:red/drop: carrying the part, direct, collision-free, clearance ≥ 0.051 m; 1.26 s, slowest joint 1 (speed-limited), 472 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:red/drop -&gt; pick/approach" classname="cell.toml">
            <system-out>move bin:red/drop -&gt; pick/approach: direct, collision-free, clearance ≥ 0.051 m; 1.26 s, slowest joint 1 (speed-limited), 457 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick/approach -&gt; bin:blue/drop" classname="cell.toml">
            <system-out>move pick/approach -&gt; bin:blue/drop: carrying the part, direct, collision-free, clearance ≥ 0.051 m; 2.01 s, slowest joint 1 (speed-limited), 829 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:blue/drop -&gt; pick/approach" classname="cell.toml">
            <system-out>move bin:blue/drop -&gt; pick/approach: direct, collision-free, clearance ≥ 0.051 m; 2.01 s, slowest joint 1 (speed-limited), 801 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick/approach -&gt; bin:green/drop" classname="cell.toml">
            <system-out>move pick/approach -&gt; bin:green/drop: carrying the part, direct, collision-free, clearance ≥ 0.051 m; 1.29 s, slowest joint 1 (speed-limited), 483 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:green/drop -&gt; pick/approach" classname="cell.toml">
            <system-out>move bin:green/drop -&gt; pick/approach: direct, collision-free, clearance ≥ 0.051 m; 1.29 s, slowest joint 1 (speed-limited), 467 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick -&gt; bin:red/drop (through pick/approach)" classname="cell.toml">
            <system-out>blend pick -&gt; bin:red/drop (through pick/approach): no stop at pick/approach, 1.47 s instead of 1.68 s (0.21 s overlap); the timed trajectory collision-free with the carried cube, clearance ≥ 0.012 m; 4485 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:red/drop -&gt; pick (through pick/approach)" classname="cell.toml">
            <system-out>blend bin:red/drop -&gt; pick (through pick/approach): no stop at pick/approach, 1.47 s instead of 1.68 s (0.21 s overlap); the timed trajectory collision-free, clearance ≥ 0.051 m; 2232 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick -&gt; bin:blue/drop (through pick/approach)" classname="cell.toml">
            <system-out>blend pick -&gt; bin:blue/drop (through pick/approach): no stop at pick/approach, 2.22 s instead of 2.43 s (0.21 s overlap); the timed trajectory collision-free with the carried cube, clearance ≥ 0.012 m; 6855 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:blue/drop -&gt; pick (through pick/approach)" classname="cell.toml">
            <system-out>blend bin:blue/drop -&gt; pick (through pick/approach): no stop at pick/approach, 2.22 s instead of 2.43 s (0.21 s overlap); the timed trajectory collision-free, clearance ≥ 0.051 m; 3370 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick -&gt; bin:green/drop (through pick/approach)" classname="cell.toml">
            <system-out>blend pick -&gt; bin:green/drop (through pick/approach): no stop at pick/approach, 1.49 s instead of 1.70 s (0.21 s overlap); the timed trajectory collision-free with the carried cube, clearance ≥ 0.012 m; 4555 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:green/drop -&gt; pick (through pick/approach)" classname="cell.toml">
            <system-out>blend bin:green/drop -&gt; pick (through pick/approach): no stop at pick/approach, 1.49 s instead of 1.70 s (0.21 s overlap); the timed trajectory collision-free, clearance ≥ 0.051 m; 2266 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="cycle:throughput" classname="cell.toml">
            <system-out>cycle time red 3.79 s, green 3.82 s, blue 5.19 s (mean 4.27 s incl. 2 × 0.20 s gripper actuation and 0.41 s the controller adds: settle waits, perception, its corrections to the cube and the drop cell): the arm moves at most 14.1 cubes/min, the producer supplies 15.0/min; throughput bound 14.1/min (set by the arm; required 10.0/min)</system-out>
        </testcase>
        <testcase name="grasp:take" classname="cell.toml">
            <system-out>grasp: the 40 mm cup&apos;s lip seals on the 60 mm face with 6.0 mm to spare on each side</system-out>
        </testcase>
        <testcase name="grasp:hold" classname="cell.toml">
            <system-out>hold: the cup holds 75.4 N at -60 kPa; the part needs 1.0 N + 0.5 N inertial (× 1.5 safety factor = 2.3 N): 73.1 N to spare</system-out>
        </testcase>
        <testcase name="torque:payload" classname="cell.toml">
            <system-out>payload: tool 0.30 kg + part 0.10 kg = 0.40 kg, the UR10&apos;s rated payload is 10.0 kg</system-out>
        </testcase>
        <testcase name="torque:joints" classname="cell.toml">
            <system-out>joint torques along every certified trajectory, peak/rated N·m (inverse dynamics, arm inertias: UR&apos;s published tensors): base 24/330, shoulder 96/330, elbow 66/150, wrist 1 5/56, wrist 2 1/56, wrist 3 0/56; highest 44 % of rating at joint 3 (elbow)</system-out>
        </testcase>
        <testcase name="release:bin:red" classname="cell.toml">
            <system-out>bin &apos;red&apos;: at the drop pose the hanging part is 590 mm above the floor (340 mm above the walls), 108 mm from the walls in plan; it holds 50 parts, full after 10.7 min at the certified 4.7/min; the 120 s certification run can bring it 19</system-out>
        </testcase>
        <testcase name="release:bin:blue" classname="cell.toml">
            <system-out>bin &apos;blue&apos;: at the drop pose the hanging part is 590 mm above the floor (340 mm above the walls), 108 mm from the walls in plan; it holds 50 parts, full after 10.7 min at the certified 4.7/min; the 120 s certification run can bring it 19</system-out>
        </testcase>
        <testcase name="release:bin:green" classname="cell.toml">
            <system-out>bin &apos;green&apos;: at the drop pose the hanging part is 590 mm above the floor (340 mm above the walls), 108 mm from the walls in plan; it holds 50 parts, full after 10.7 min at the certified 4.7/min; the 120 s certification run can bring it 19</system-out>
        </testcase>
        <testcase name="camera:camera/field-of-view" classname="cell.toml">
            <system-out>the top face of a cube at the pick point is in view: u 109…147 px, v 45…83 px of 256×128</system-out>
        </testcase>
        <testcase name="camera:camera/line-of-sight" classname="cell.toml">
            <system-out>nothing in the cell blocks the camera&apos;s view of the pick point (9 lines of sight)</system-out>
        </testcase>
    </testsuite>
    <testsuite name="obstacle_in_path.toml" tests="47" skipped="1" errors="0" failures="3">
        <testcase name="motion:pick/approach -&gt; bin:red/drop" classname="obstacle_in_path.toml">
            <failure message="move pick/approach -&gt; bin:red/drop: carrying the part, no collision-free path found within the 1 ms planning budget; in the direct path: obstacle &apos;pillar&apos; (collision along the path: wrist 3 hits obstacle &apos;pillar&apos; (obstacle:pillar), clearance -0.0011 m at 42 % of the move)">move pick/approach -&gt; bin:red/drop: carrying the part, no collision-free path found within the 1 ms planning budget; in the direct path: obstacle &apos;pillar&apos; (collision along the path: wrist 3 hits obstacle &apos;pillar&apos; (obstacle:pillar), clearance -0.0011 m at 42 % of the move)
binding: collision along the path: wrist 3 hits obstacle &apos;pillar&apos; (obstacle:pillar), clearance -0.0011 m at 42 % of the move
fix: moving obstacle &apos;pillar&apos; 0.14 m (by x -0.00 m, y -0.14 m) fixes this</failure>
        </testcase>
        <testcase name="motion:bin:red/drop -&gt; pick/approach" classname="obstacle_in_path.toml">
            <failure message="move bin:red/drop -&gt; pick/approach: no collision-free path found within the 1 ms planning budget; in the direct path: obstacle &apos;pillar&apos; (collision along the path: wrist 2 hits obstacle &apos;pillar&apos; (obstacle:pillar), clearance -0.0013 m at 42 % of the move)">move bin:red/drop -&gt; pick/approach: no collision-free path found within the 1 ms planning budget; in the direct path: obstacle &apos;pillar&apos; (collision along the path: wrist 2 hits obstacle &apos;pillar&apos; (obstacle:pillar), clearance -0.0013 m at 42 % of the move)
binding: collision along the path: wrist 2 hits obstacle &apos;pillar&apos; (obstacle:pillar), clearance -0.0013 m at 42 % of the move
fix: moving obstacle &apos;pillar&apos; 0.14 m (by x -0.00 m, y -0.14 m) fixes this</failure>
        </testcase>
        <testcase name="cycle:throughput" classname="obstacle_in_path.toml">
            <failure message="cycle time red 4.07 s, green 3.78 s, blue 5.18 s (mean 4.34 s incl. 2 × 0.20 s gripper actuation and 0.35 s the controller adds: settle waits, perception, its corrections to the cube and the drop cell): the arm moves at most 13.8 cubes/min, the producer supplies 15.0/min; throughput bound 13.8/min (set by the arm; required 10.0/min); not certified: timed with the straight move of pick/approach -&gt; bin:red/drop, bin:red/drop -&gt; pick/approach, for which no collision-free path was found">cycle time red 4.07 s, green 3.78 s, blue 5.18 s (mean 4.34 s incl. 2 × 0.20 s gripper actuation and 0.35 s the controller adds: settle waits, perception, its corrections to the cube and the drop cell): the arm moves at most 13.8 cubes/min, the producer supplies 15.0/min; throughput bound 13.8/min (set by the arm; required 10.0/min); not certified: timed with the straight move of pick/approach -&gt; bin:red/drop, bin:red/drop -&gt; pick/approach, for which no collision-free path was found
follows from: motion:pick/approach -&gt; bin:red/drop
binding: pick/approach -&gt; bin:red/drop: no collision-free path, the cycle cannot run as timed</failure>
        </testcase>
        <testcase name="motion:pick -&gt; bin:red/drop (through pick/approach)" classname="obstacle_in_path.toml">
            <system-out>blend pick -&gt; bin:red/drop (through pick/approach): not tried: the move pick/approach -&gt; bin:red/drop is without a collision-free path within the planning budget, and a blend joins two direct moves; the cycle stops at pick/approach there</system-out>
        </testcase>
        <testcase name="motion:bin:red/drop -&gt; pick (through pick/approach)" classname="obstacle_in_path.toml">
            <system-out>blend bin:red/drop -&gt; pick (through pick/approach): not tried: the move bin:red/drop -&gt; pick/approach is without a collision-free path within the planning budget, and a blend joins two direct moves; the cycle stops at pick/approach there</system-out>
        </testcase>
        <testcase name="simulation:certification" classname="obstacle_in_path.toml">
            <skipped message="skipped: simulation not run (--no-sim)"/>
        </testcase>
        <testcase name="layout:fixtures" classname="obstacle_in_path.toml">
            <system-out>no fixtures overlap; smallest gap 0.276 m, between obstacle &apos;gantry_post_right&apos; and obstacle &apos;pillar&apos; (obstacle:gantry_post_right / obstacle:pillar)</system-out>
        </testcase>
        <testcase name="layout:robot mounting" classname="obstacle_in_path.toml">
            <system-out>robot mounting: the closest pair no configuration changes is shoulder ↔ the floor, 0.038 m ≥ 0.010 m (checked once, left out of the targets&apos; clearance)</system-out>
        </testcase>
        <testcase name="reach:home" classname="obstacle_in_path.toml">
            <system-out>home configuration reachable</system-out>
        </testcase>
        <testcase name="margins:home" classname="obstacle_in_path.toml">
            <system-out>home configuration: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:pick/approach" classname="obstacle_in_path.toml">
            <system-out>pick approach/retreat pose reachable on branch L-U-F at all 9 poses of the pick region</system-out>
        </testcase>
        <testcase name="margins:pick/approach" classname="obstacle_in_path.toml">
            <system-out>pick approach/retreat pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:pick" classname="obstacle_in_path.toml">
            <system-out>pick pose reachable on branch L-U-F at all 9 poses of the pick region</system-out>
        </testcase>
        <testcase name="margins:pick" classname="obstacle_in_path.toml">
            <system-out>pick pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:red/approach" classname="obstacle_in_path.toml">
            <system-out>bin &apos;red&apos;: drop approach/retreat pose reachable on branch L-U-F</system-out>
        </testcase>
        <testcase name="margins:bin:red/approach" classname="obstacle_in_path.toml">
            <system-out>bin &apos;red&apos;: drop approach/retreat pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:red/drop" classname="obstacle_in_path.toml">
            <system-out>bin &apos;red&apos;: drop pose reachable on branch L-U-F</system-out>
        </testcase>
        <testcase name="margins:bin:red/drop" classname="obstacle_in_path.toml">
            <system-out>bin &apos;red&apos;: drop pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:blue/approach" classname="obstacle_in_path.toml">
            <system-out>bin &apos;blue&apos;: drop approach/retreat pose reachable on branch L-U-F</system-out>
        </testcase>
        <testcase name="margins:bin:blue/approach" classname="obstacle_in_path.toml">
            <system-out>bin &apos;blue&apos;: drop approach/retreat pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:blue/drop" classname="obstacle_in_path.toml">
            <system-out>bin &apos;blue&apos;: drop pose reachable on branch L-U-F</system-out>
        </testcase>
        <testcase name="margins:bin:blue/drop" classname="obstacle_in_path.toml">
            <system-out>bin &apos;blue&apos;: drop pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:green/approach" classname="obstacle_in_path.toml">
            <system-out>bin &apos;green&apos;: drop approach/retreat pose reachable on branch L-U-F</system-out>
        </testcase>
        <testcase name="margins:bin:green/approach" classname="obstacle_in_path.toml">
            <system-out>bin &apos;green&apos;: drop approach/retreat pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="reach:bin:green/drop" classname="obstacle_in_path.toml">
            <system-out>bin &apos;green&apos;: drop pose reachable on branch L-U-F</system-out>
        </testcase>
        <testcase name="margins:bin:green/drop" classname="obstacle_in_path.toml">
            <system-out>bin &apos;green&apos;: drop pose: every margin meets its threshold</system-out>
        </testcase>
        <testcase name="branch:cycle" classname="obstacle_in_path.toml">
            <system-out>branch L-U-F (the branch with the shortest cycle that serves every target) serves the pick and all 3 drops without a wrist flip; joints 2–5 change by at most 38° between the pick and a drop</system-out>
        </testcase>
        <testcase name="motion:home -&gt; pick/approach" classname="obstacle_in_path.toml">
            <system-out>move home -&gt; pick/approach: direct, collision-free, clearance ≥ 0.050 m; 1.33 s, slowest joint 6 (acceleration-limited), 124 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick/approach -&gt; pick" classname="obstacle_in_path.toml">
            <system-out>move pick/approach -&gt; pick: direct, collision-free, clearance ≥ 0.052 m; 0.42 s, slowest joint 4 (acceleration-limited), 33 checks ≤ 0.0098 m apart</system-out>
        </testcase>
        <testcase name="motion:pick -&gt; pick/approach" classname="obstacle_in_path.toml">
            <system-out>move pick -&gt; pick/approach: carrying the part, direct, collision-free, clearance ≥ 0.012 m; 0.42 s, slowest joint 4 (acceleration-limited), 85 checks ≤ 0.0099 m apart</system-out>
        </testcase>
        <testcase name="motion:pick/approach -&gt; bin:blue/drop" classname="obstacle_in_path.toml">
            <system-out>move pick/approach -&gt; bin:blue/drop: carrying the part, direct, collision-free, clearance ≥ 0.051 m; 2.01 s, slowest joint 1 (speed-limited), 829 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:blue/drop -&gt; pick/approach" classname="obstacle_in_path.toml">
            <system-out>move bin:blue/drop -&gt; pick/approach: direct, collision-free, clearance ≥ 0.051 m; 2.01 s, slowest joint 1 (speed-limited), 801 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick/approach -&gt; bin:green/drop" classname="obstacle_in_path.toml">
            <system-out>move pick/approach -&gt; bin:green/drop: carrying the part, direct, collision-free, clearance ≥ 0.051 m; 1.26 s, slowest joint 1 (speed-limited), 472 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:green/drop -&gt; pick/approach" classname="obstacle_in_path.toml">
            <system-out>move bin:green/drop -&gt; pick/approach: direct, collision-free, clearance ≥ 0.051 m; 1.26 s, slowest joint 1 (speed-limited), 457 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick -&gt; bin:blue/drop (through pick/approach)" classname="obstacle_in_path.toml">
            <system-out>blend pick -&gt; bin:blue/drop (through pick/approach): no stop at pick/approach, 2.22 s instead of 2.43 s (0.21 s overlap); the timed trajectory collision-free with the carried cube, clearance ≥ 0.012 m; 6855 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:blue/drop -&gt; pick (through pick/approach)" classname="obstacle_in_path.toml">
            <system-out>blend bin:blue/drop -&gt; pick (through pick/approach): no stop at pick/approach, 2.22 s instead of 2.43 s (0.21 s overlap); the timed trajectory collision-free, clearance ≥ 0.051 m; 3370 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:pick -&gt; bin:green/drop (through pick/approach)" classname="obstacle_in_path.toml">
            <system-out>blend pick -&gt; bin:green/drop (through pick/approach): no stop at pick/approach, 1.47 s instead of 1.68 s (0.21 s overlap); the timed trajectory collision-free with the carried cube, clearance ≥ 0.012 m; 4485 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="motion:bin:green/drop -&gt; pick (through pick/approach)" classname="obstacle_in_path.toml">
            <system-out>blend bin:green/drop -&gt; pick (through pick/approach): no stop at pick/approach, 1.47 s instead of 1.68 s (0.21 s overlap); the timed trajectory collision-free, clearance ≥ 0.051 m; 2232 checks ≤ 0.0100 m apart</system-out>
        </testcase>
        <testcase name="grasp:take" classname="obstacle_in_path.toml">
            <system-out>grasp: the 40 mm cup&apos;s lip seals on the 60 mm face with 6.0 mm to spare on each side</system-out>
        </testcase>
        <testcase name="grasp:hold" classname="obstacle_in_path.toml">
            <system-out>hold: the cup holds 75.4 N at -60 kPa; the part needs 1.0 N + 0.5 N inertial (× 1.5 safety factor = 2.3 N): 73.1 N to spare</system-out>
        </testcase>
        <testcase name="torque:payload" classname="obstacle_in_path.toml">
            <system-out>payload: tool 0.30 kg + part 0.10 kg = 0.40 kg, the UR10&apos;s rated payload is 10.0 kg</system-out>
        </testcase>
        <testcase name="torque:joints" classname="obstacle_in_path.toml">
            <system-out>joint torques along every certified trajectory, peak/rated N·m (inverse dynamics, arm inertias: UR&apos;s published tensors): base 24/330, shoulder 94/330, elbow 54/150, wrist 1 4/56, wrist 2 1/56, wrist 3 0/56; highest 36 % of rating at joint 3 (elbow)</system-out>
        </testcase>
        <testcase name="release:bin:red" classname="obstacle_in_path.toml">
            <system-out>bin &apos;red&apos;: at the drop pose the hanging part is 590 mm above the floor (340 mm above the walls), 108 mm from the walls in plan; it holds 50 parts, full after 10.9 min at the certified 4.6/min; the 120 s certification run can bring it 19</system-out>
        </testcase>
        <testcase name="release:bin:blue" classname="obstacle_in_path.toml">
            <system-out>bin &apos;blue&apos;: at the drop pose the hanging part is 590 mm above the floor (340 mm above the walls), 108 mm from the walls in plan; it holds 50 parts, full after 10.9 min at the certified 4.6/min; the 120 s certification run can bring it 19</system-out>
        </testcase>
        <testcase name="release:bin:green" classname="obstacle_in_path.toml">
            <system-out>bin &apos;green&apos;: at the drop pose the hanging part is 590 mm above the floor (340 mm above the walls), 108 mm from the walls in plan; it holds 50 parts, full after 10.9 min at the certified 4.6/min; the 120 s certification run can bring it 19</system-out>
        </testcase>
        <testcase name="camera:camera/field-of-view" classname="obstacle_in_path.toml">
            <system-out>the top face of a cube at the pick point is in view: u 109…147 px, v 45…83 px of 256×128</system-out>
        </testcase>
        <testcase name="camera:camera/line-of-sight" classname="obstacle_in_path.toml">
            <system-out>nothing in the cell blocks the camera&apos;s view of the pick point (9 lines of sight)</system-out>
        </testcase>
    </testsuite>
</testsuites>
