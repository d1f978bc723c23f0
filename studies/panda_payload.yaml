# yaml-language-server: $schema=../docs/study.schema.json
# Franka Emika Panda with its hand, fingers locked half open, and a 2.5 kg test payload held at
# the tool centre point, its CoM 8 cm across the flange axis so that joint 7 carries torque.
# (With 1.5 kg at 3 cm, joint 7 could reach at most AF 5.0e-3 at t_f = 2 s, the others 0.85-4.4;
# no route found an equal-life motion there: joint 7's load is what a test payload must supply.)
name: panda_payload
description: Panda with locked fingers and a 2.5 kg off-axis test payload at the TCP, cycle times 2 and 4 s.

robot:
  file: ../robots/panda.yaml
  payload:
    parent_link: panda_hand_tcp
    p_m: [0.08, 0, 0]
    mass_kg: 2.5
    com_m: [0, 0, 0.02]
    # solid block 0.08 x 0.08 x 0.04 m about its CoM: m/12 (b^2 + c^2), ...
    inertia_kgm2: {Ixx: 0.001667, Ixy: 0, Ixz: 0, Iyy: 0.001667, Iyz: 0, Izz: 0.002667}
    shape: {box_m: [0.08, 0.08, 0.04]}      # the block, for the clearance checks

workcell:            # floor-mounted: the base plane is the floor; 2 cm clearance everywhere
  floor_z_m: 0.0
  clearance_m: 0.02

joints:
  - {name: panda_joint1, start_deg: -90, end_deg: 90}
  - {name: panda_joint2, start_deg: -30, end_deg: 30}
  # joints 3 and 5 start at 0, not -45 deg: there the payload sat 7.7 mm inside link 1
  - {name: panda_joint3, start_deg: 0, end_deg: 45}
  - {name: panda_joint4, start_deg: -150, end_deg: -60}
  - {name: panda_joint5, start_deg: 0, end_deg: 45}
  - {name: panda_joint6, start_deg: 60, end_deg: 150}
  - {name: panda_joint7, start_deg: -90, end_deg: 90}

motion:
  cycle_times_s: [2, 4]
  control_points: 10
  dt_s: 0.01
  objectives: [equalize, shortest]
  torque_rate_max_Nm_s: 1000      # Franka's joint torque-rate limit (control parameters)

reliability:
  confidence: 0.90
  samples: 1
  duty_h_per_day: 20

assumptions:
  - item: Test payload
    value: 2.5 kg block at the TCP, CoM 8 cm off the flange axis
    source: ASSUMPTION - within the Panda's 3 kg rated payload
  - item: Torque-rate limit
    value: 1000 N m/s every joint
    source: Franka documentation, robot and interface specifications (joint control parameters)
  - item: Confidence level and samples
    value: CL = 90 %, n = 1 robot
    source: ASSUMPTION - common zero-failure demonstration target
