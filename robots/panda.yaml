# yaml-language-server: $schema=../docs/robot.schema.json
# Franka Emika Panda, URDF from the example-robot-data package (see the header of panda.urdf
# for source and licence). Joint limits are read from the URDF's <limit> tags (87 / 12 N m,
# 2.175 / 2.61 rad/s, angles as in Franka's documentation). The hand's two prismatic finger
# joints carry no gearbox under test: the studies lock them (panda_finger_joint2 is a <mimic>
# of panda_finger_joint1, so both are locked, at the same opening).
#
# Gearboxes: Franka publishes no gearbox data. ASSUMED strain-wave gears with a 100:1 ratio
# (rated at 2000 rpm input = 20 rpm output), rated torque = 0.45 x the URDF effort limit, i.e.
# a repeated-peak torque about 2.2 x rated as for strain-wave gears (../shared/paper/NOTES.md
# §5: repeated peak ~ 2x rated), CSF life L10 = 7000 h. Replace by the supplier's figures.
description: Franka Emika Panda from example-robot-data, strain-wave gears assumed.
robot:
  name: Franka Emika Panda (example-robot-data)
  source: urdf
  urdf: panda.urdf      # relative to this file
  srdf: panda.srdf      # disable_collisions pairs (example-robot-data, unchanged)
  gravity_m_s2: 9.81
  rated_payload_kg: 3
  rated_payload_source: "Franka Emika, Panda datasheet: payload 3 kg"
  locked_joints: {panda_finger_joint1: 0.02, panda_finger_joint2: 0.02}   # m, fingers half open
# Franka's own motion limits (the robot aborts a motion beyond its acceleration or jerk limit
# and limits the torque rate), as libfranka 0.9.2, the last release for the Panda, states them
# (it compares with them less kLimitEps = 1e-3); velocities are the URDF's (Franka's soft
# limits, 2.175 / 2.61 rad/s).
joints:
  - {name: panda_joint1, qdd_max_rad_s2: 15, qddd_max_rad_s3: 7500, tau_rate_max_Nm_s: 1000,
     limits_source: &franka "libfranka 0.9.2 franka/rate_limiting.h (Panda): kMaxJointAcceleration, kMaxJointJerk, kMaxTorqueRate",
     gearbox: &large
      {type: strain-wave gear 100:1 (assumed), rated_torque_Nm: 39, rated_speed_rpm: 20,
       alpha: 3, life_h: 7000, life_p: 0.10, weibull_beta: 1.5, peak_torque_Nm: 87,
       source: "ASSUMED: rated = 0.45 x URDF effort, CSF life; no Franka data published"}}
  - {name: panda_joint2, qdd_max_rad_s2: 7.5, qddd_max_rad_s3: 3750, tau_rate_max_Nm_s: 1000,
     limits_source: *franka, gearbox: *large}
  - {name: panda_joint3, qdd_max_rad_s2: 10, qddd_max_rad_s3: 5000, tau_rate_max_Nm_s: 1000,
     limits_source: *franka, gearbox: *large}
  - {name: panda_joint4, qdd_max_rad_s2: 12.5, qddd_max_rad_s3: 6250, tau_rate_max_Nm_s: 1000,
     limits_source: *franka, gearbox: *large}
  - {name: panda_joint5, qdd_max_rad_s2: 15, qddd_max_rad_s3: 7500, tau_rate_max_Nm_s: 1000,
     limits_source: *franka, gearbox: &small
      {type: strain-wave gear 100:1 (assumed), rated_torque_Nm: 5.4, rated_speed_rpm: 20,
       alpha: 3, life_h: 7000, life_p: 0.10, weibull_beta: 1.5, peak_torque_Nm: 12,
       source: "ASSUMED: rated = 0.45 x URDF effort, CSF life; no Franka data published"}}
  - {name: panda_joint6, qdd_max_rad_s2: 20, qddd_max_rad_s3: 10000, tau_rate_max_Nm_s: 1000,
     limits_source: *franka, gearbox: *small}
  - {name: panda_joint7, qdd_max_rad_s2: 20, qddd_max_rad_s3: 10000, tau_rate_max_Nm_s: 1000,
     limits_source: *franka, gearbox: *small}
assumptions:
  - item: Panda gearboxes
    value: strain-wave 100:1, rated torque 39 N m (joints 1-4) and 5.4 N m (joints 5-7)
    source: ASSUMPTION - 0.45 x the URDF effort limits (repeated peak ~ 2x rated, NOTES.md §5)
  - item: Weibull shape beta
    value: 1.5 every joint
    source: ASSUMPTION - typical of bearing-governed gearbox wear-out; replace by supplier data
