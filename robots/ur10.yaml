# yaml-language-server: $schema=../docs/robot.schema.json
# Universal Robots UR10 (CB3), the URDF exactly as the example-robot-data package (PyPI) ships it,
# found through its package:// URI (pip install example-robot-data; altplan/packages.py says
# where it is looked for). Joint limits are read from the URDF's <limit> tags (angles +-360 deg,
# elbow +-180 deg; 330 / 150 / 54 N m) but the speeds, UR's published 120 / 180 deg/s (the URDF
# says 2.16 / 3.15 / 3.2 rad/s).
#
# Gearboxes: UR publishes no gearbox data. ASSUMED Harmonic Drive CSF sizes whose repeated peak
# torque matches the URDF's effort limits at 100:1 (size 32: 333 N m vs 330; size 25: 157 vs
# 150 for the elbow; size 17: 54 vs 54), figures as recalled from the CSF catalogue (rated
# torque at 2000 rpm input = 20 rpm output, L10 = 7000 h): verify before a plan is signed.
# SRDF: example-robot-data ships none for the UR10; the UR5's (same link names, same adjacency:
# it disables adjacent links and the wrist links among themselves) is used.
description: UR10 from example-robot-data (as shipped), strain-wave gears assumed from the CSF catalogue.
robot:
  name: Universal Robots UR10 (example-robot-data)
  source: urdf
  urdf: package://example-robot-data/robots/ur_description/urdf/ur10_robot.urdf
  srdf: ur5.srdf
  gravity_m_s2: 9.81
  rated_payload_kg: 10
  rated_payload_source: "Universal Robots, UR10 technical specifications (CB3): payload 10 kg"
  controller: universal_robots
  controller_period_s: 0.008   # CB3 controller, 125 Hz (e-Series: 0.002)
joints:
  - {name: shoulder_pan_joint, qd_max_rpm: 20, limits_source: &ur "UR10 technical specifications (CB3): joint speed 120 deg/s base and
       shoulder, 180 deg/s elbow and wrists;
       UR publishes no joint acceleration or jerk limit (ur_moveit_config joint_limits.yaml:
       the robot has none but its torques)",
     gearbox: &csf32
      {type: strain-wave gear CSF-32-100 (assumed), rated_torque_Nm: 137, rated_speed_rpm: 20,
       alpha: 3, life_h: 7000, life_p: 0.10, weibull_beta: 1.5, peak_torque_Nm: 333,
       momentary_torque_Nm: 647, avg_torque_max_Nm: 216, avg_speed_max_rpm: 30,
       source: "Harmonic Drive CSF catalogue, size 32, ratio 100 (figures as recalled; verify)"}}
  - {name: shoulder_lift_joint, qd_max_rpm: 20, limits_source: *ur, gearbox: *csf32}
  - {name: elbow_joint, qd_max_rpm: 30, limits_source: *ur, gearbox:
      {type: strain-wave gear CSF-25-100 (assumed), rated_torque_Nm: 67, rated_speed_rpm: 20,
       alpha: 3, life_h: 7000, life_p: 0.10, weibull_beta: 1.5, peak_torque_Nm: 157,
       momentary_torque_Nm: 284, avg_torque_max_Nm: 108, avg_speed_max_rpm: 35,
       source: "Harmonic Drive CSF catalogue, size 25, ratio 100 (figures as recalled; verify)"}}
  - {name: wrist_1_joint, qd_max_rpm: 30, limits_source: *ur, gearbox: &csf17
      {type: strain-wave gear CSF-17-100 (assumed), rated_torque_Nm: 31, rated_speed_rpm: 20,
       alpha: 3, life_h: 7000, life_p: 0.10, weibull_beta: 1.5, peak_torque_Nm: 54,
       momentary_torque_Nm: 86, avg_torque_max_Nm: 39, avg_speed_max_rpm: 35,
       source: "Harmonic Drive CSF catalogue, size 17, ratio 100 (figures as recalled; verify)"}}
  - {name: wrist_2_joint, qd_max_rpm: 30, limits_source: *ur, gearbox: *csf17}
  - {name: wrist_3_joint, qd_max_rpm: 30, limits_source: *ur, gearbox: *csf17}
assumptions:
  - item: UR10 gearboxes
    value: Harmonic Drive CSF-32-100 (base, shoulder), CSF-25-100 (elbow), CSF-17-100 (wrists)
    source: >-
      ASSUMPTION - sizes whose repeated-peak torque matches the URDF effort limits; UR publishes
      no gearbox data. Figures as recalled from the CSF catalogue, to be verified.
  - item: Average input speed limit
    value: 3000 rpm input (size 32), 3500 rpm (sizes 17, 25) at 100:1
    source: Harmonic Drive CSF catalogue, limit for average input speed (grease lubrication)
  - item: Weibull shape beta
    value: 1.5 every joint
    source: ASSUMPTION - typical of bearing-governed gearbox wear-out; replace by supplier data
  - item: SRDF
    value: the UR5's disable_collisions pairs (same link names)
    source: example-robot-data ships no UR10 SRDF
