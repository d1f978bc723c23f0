# yaml-language-server: $schema=../docs/study.schema.json
# The paper's study: Yoo, Jang, Lee, Park, "Optimal Robot Motion for Accelerated Life Testing of a
# 6-DoF Industrial Robot", Appl. Sci. 2020, 10(21), 7459 (../shared/paper/).
# Units are in the key names. Angles in degrees, speeds in rpm, torques in N m.
# The robot (Tables 1-3, sign set F1, the paper's 5.785 kg payload, assumed gearbox lives) is in
# ../robots/yoo2020_f1.yaml; this file holds the test: poses, cycle times, reliability targets.
name: yoo2020_search
description: >-
  The paper's robot, poses and life targets (as yoo2020.yaml), with cycle time and control points
  chosen by the tool: t_f searched in 2-10 s for m = 10, 15 and 20, the shortest test recommended.

robot: {file: ../robots/yoo2020_f1.yaml}

# Table 4 start/end poses.
joints:
  - {name: J1, start_deg: 120, end_deg: -120}
  - {name: J2, start_deg: -40, end_deg: 40}
  - {name: J3, start_deg: -40, end_deg: 60}
  - {name: J4, start_deg: -10, end_deg: 30}
  - {name: J5, start_deg: -30, end_deg: 35}
  - {name: J6, start_deg: 170, end_deg: -170}

motion:
  cycle_times_s: {min_s: 2, max_s: 10}   # searched: coarse 2, 4, .., 10 s, then bisection
  control_points: [10, 15, 20]            # the paper's 10, and two finer splines
  spline_order: 3        # cubic, C2 (Section 5.1)
  dt_s: 0.01             # 10 ms sampling of Eq. (10) (Section 5.2)
  objectives: [equalize, shortest]
  torque_margin: 1.0     # allowed fraction of tau_max; 1.0 as in the paper
  torque_rate_max_Nm_s: null

reliability:
  confidence: 0.90
  samples: 1
  duty_h_per_day: 20

# The robot's assumptions (signs, rated torque, alpha, gearbox life, beta) are in its file.
assumptions:
  - item: Confidence level and samples
    value: CL = 90 %, n = 1 robot
    source: ASSUMPTION - common zero-failure demonstration target
  - item: Duty
    value: 20 h per day
    source: ASSUMPTION - test rig availability
