# yaml-language-server: $schema=../docs/study.schema.json
# UR5 with a 4 kg test payload: a 15 x 10 x 6 cm steel block bolted to the tool flange (tool0)
# through a 3 cm adapter, turned 90 deg about the flange axis, its CoM 5 cm off that axis so
# that wrist_3 carries inertia and gravity torque (without it wrist_3 reaches at most AF ~ 2.5e-4
# at 2 s while shoulder_lift cannot go below ~ 1.6e-4: ../shared/paper/NOTES.md §5).
name: ur5_search
description: UR5 with the 4 kg off-axis test payload of ur5_payload.yaml; cycle time (1.5-6 s) and
  control points (10, 14) chosen by the tool.

robot:
  file: ../robots/ur5.yaml
  payload:
    parent_link: tool0
    p_m: [0, 0, 0.03]                       # adapter plate, along the flange axis
    R: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]   # block turned 90 deg about the flange axis
    mass_kg: 4.0
    com_m: [0.05, 0, 0.03]                  # in the payload frame
    # solid block 0.15 x 0.10 x 0.06 m about its CoM: m/12 (b^2 + c^2), ...
    inertia_kgm2: {Ixx: 0.004533, Ixy: 0, Ixz: 0, Iyy: 0.0087, Iyz: 0, Izz: 0.010833}
    shape: {box_m: [0.15, 0.10, 0.06]}      # the block, for the clearance checks

workcell:            # floor-mounted: the base plane is the floor; 2 cm clearance everywhere
  floor_z_m: 0.0
  clearance_m: 0.02

joints:
  - {name: shoulder_pan_joint, start_deg: -90, end_deg: 90}
  - {name: shoulder_lift_joint, start_deg: -110, end_deg: -70}
  - {name: elbow_joint, start_deg: 100, end_deg: 60}
  - {name: wrist_1_joint, start_deg: -80, end_deg: -110}
  - {name: wrist_2_joint, start_deg: -90, end_deg: -60}
  - {name: wrist_3_joint, start_deg: -90, end_deg: 90}

motion:
  cycle_times_s: {min_s: 1.5, max_s: 6}   # searched: coarse 1.5, 2.62, 3.75, 4.88, 6 s
  control_points: [10, 14]
  dt_s: 0.01
  objectives: [equalize, shortest]

reliability:
  confidence: 0.90
  samples: 1
  duty_h_per_day: 20

assumptions:
  - item: Test payload
    value: 4 kg steel block 15 x 10 x 6 cm, CoM 5 cm off the flange axis
    source: ASSUMPTION - within the UR5's 5 kg rated payload
  - item: Confidence level and samples
    value: CL = 90 %, n = 1 robot
    source: ASSUMPTION - common zero-failure demonstration target
