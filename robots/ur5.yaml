# yaml-language-server: $schema=../docs/robot.schema.json
# Universal Robots UR5 (CB3), URDF from the example-robot-data package (see the header of
# ur5.urdf for source and licence). Joint limits are read from the URDF's <limit> tags
# (angles +-360 deg, elbow +-180 deg; 150 / 28 N m) but the speeds, UR's published 180 deg/s
# (the URDF says 3.15 / 3.2 rad/s).
#
# Gearboxes: UR publishes no gearbox data (its joints use an in-house strain-wave gear, US
# patent 11796045 B2). The figures below are ASSUMED to be those of the Harmonic Drive CSF
# catalogue sizes whose limit for repeated peak torque matches the URDF's effort limits at a
# 100:1 ratio (size 25: 157 N m vs 150; size 14: 28 N m vs 28). They are catalogue values as
# recalled, not read from the catalogue page: check them against Harmonic Drive's CSF catalogue
# (rated torque at 2000 rpm input, i.e. 20 rpm output at 100:1; L10 = 7000 h for CSF) before a
# plan is signed.
description: UR5 from example-robot-data, strain-wave gears assumed from the CSF catalogue.
robot:
  name: Universal Robots UR5 (example-robot-data)
  source: urdf
  urdf: ur5.urdf        # relative to this file
  srdf: ur5.srdf        # disable_collisions pairs (example-robot-data, unchanged)
  gravity_m_s2: 9.81
  rated_payload_kg: 5
  rated_payload_source: "Universal Robots, UR5 technical specifications (CB3): payload 5 kg"
  controller: universal_robots
  controller_period_s: 0.008   # CB3 controller, 125 Hz (e-Series: 0.002)
joints:
  - {name: shoulder_pan_joint, qd_max_rpm: 30, limits_source: &ur "UR5 technical specifications (CB3): joint speed 180 deg/s, all joints;
       UR publishes no joint acceleration or jerk limit (ur_moveit_config joint_limits.yaml:
       the robot has none but its torques)",
     gearbox: &csf25
      {type: strain-wave gear CSF-25-100 (assumed), rated_torque_Nm: 67, rated_speed_rpm: 20,
       alpha: 3, life_h: 7000, life_p: 0.10, weibull_beta: 1.5, peak_torque_Nm: 157,
       momentary_torque_Nm: 284, avg_torque_max_Nm: 108, avg_speed_max_rpm: 35,
       source: "Harmonic Drive CSF catalogue, size 25, ratio 100 (figures as recalled; verify)"}}
  - {name: shoulder_lift_joint, qd_max_rpm: 30, limits_source: *ur, gearbox: *csf25}
  - {name: elbow_joint, qd_max_rpm: 30, limits_source: *ur, gearbox: *csf25}
  - {name: wrist_1_joint, qd_max_rpm: 30, limits_source: *ur, gearbox: &csf14
      {type: strain-wave gear CSF-14-100 (assumed), rated_torque_Nm: 7.8, rated_speed_rpm: 20,
       alpha: 3, life_h: 7000, life_p: 0.10, weibull_beta: 1.5, peak_torque_Nm: 28,
       momentary_torque_Nm: 54, avg_torque_max_Nm: 11, avg_speed_max_rpm: 35,
       source: "Harmonic Drive CSF catalogue, size 14, ratio 100 (figures as recalled; verify)"}}
  - {name: wrist_2_joint, qd_max_rpm: 30, limits_source: *ur, gearbox: *csf14}
  - {name: wrist_3_joint, qd_max_rpm: 30, limits_source: *ur, gearbox: *csf14}
assumptions:
  - item: UR5 gearboxes
    value: Harmonic Drive CSF-25-100 (base, shoulder, elbow) and CSF-14-100 (wrists)
    source: >-
      ASSUMPTION - sizes whose repeated-peak torque matches the URDF effort limits; UR publishes
      no gearbox data. Figures as recalled from the CSF catalogue, to be verified.
  - item: Average input speed limit
    value: 3500 rpm input = 35 rpm output at 100:1
    source: Harmonic Drive CSF catalogue, limit for average input speed (grease lubrication)
  - item: Weibull shape beta
    value: 1.5 every joint
    source: ASSUMPTION - typical of bearing-governed gearbox wear-out; replace by supplier data
