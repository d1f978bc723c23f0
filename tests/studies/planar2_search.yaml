# Test study: the design search (issue 9) on the two-link arm of planar2.yaml: t_f chosen in
# [1, 3] s for m = 6 and 10; a case costs ~1 s, the whole search ~1 min on 2 cores.
name: planar2_search
description: Two-link planar arm, cycle time and control points chosen by the tool (test fixture).

robot:
  name: planar 2-link arm (test fixture)
  source: urdf
  urdf: ../robots/planar2.urdf
  gravity_m_s2: 9.81

joints:
  - {name: shoulder, q_min_deg: -170, q_max_deg: 170, qd_max_rpm: 60, tau_max_Nm: 90, start_deg: -45, end_deg: 60,
     gearbox: {type: test reducer, rated_torque_Nm: 60, rated_speed_rpm: 15, alpha: 3, life_h: 6000, life_p: 0.10, weibull_beta: 1.5}}
  - {name: elbow, q_min_deg: -170, q_max_deg: 170, qd_max_rpm: 60, tau_max_Nm: 30, start_deg: 30, end_deg: -40,
     gearbox: {type: test reducer, rated_torque_Nm: 20, rated_speed_rpm: 15, alpha: 3, life_h: 6000, life_p: 0.10, weibull_beta: 1.5}}

motion:
  cycle_times_s: {min_s: 1, max_s: 3, resolution_s: 0.25}
  control_points: [6, 10]
  dt_s: 0.01
  objectives: [equalize, shortest]

reliability:
  confidence: 0.90
  samples: 1
  duty_h_per_day: 20
  max_calendar_days: 100000
