# Robustness seed 10 case02 (benchmarks/bench_robustness.py, drawn, not written for a fix): a
# UR5 with a 2.59 kg steel block 4.5 cm off the flange axis, t_f = 4.5 s, on the floor with 2 cm
# clearance and the maker's SRDF. At m = 17 the max-min relaxation from the uniform motion has
# its weakest joint near the bound and the others up to 30x above it; Shortest from there broke
# SLSQP's subproblem ("more than 3*n iterations in LSQ subproblem") far from equal life.
name: ur5_band_route
robot:
  file: ../../robots/ur5.yaml
  payload:
    parent_link: tool0
    p_m: [0, 0, 0]
    mass_kg: 2.586
    com_m: [0.0436, -0.01, 0.0262]
    inertia_kgm2: {Ixx: 0.0014822536650965603, Iyy: 0.0030074295699720924,
                   Izz: 0.003749716957757478, Ixy: 0, Ixz: 0, Iyz: 0}
    shape: {box_m: [0.1106, 0.0718, 0.0414]}
workcell: {floor_z_m: 0.0, clearance_m: 0.02}
joints:
  - {name: shoulder_pan_joint, start_deg: -229.29, end_deg: -237.49}
  - {name: shoulder_lift_joint, start_deg: 273.08, end_deg: 222.47}
  - {name: elbow_joint, start_deg: 51.71, end_deg: 60.96}
  - {name: wrist_1_joint, start_deg: -78.07, end_deg: -111.41}
  - {name: wrist_2_joint, start_deg: 276.05, end_deg: 288.0}
  - {name: wrist_3_joint, start_deg: 0.1, end_deg: -44.3}
motion:
  cycle_times_s: [4.5]
  dt_s: 0.01
  objectives: [equalize, shortest]
reliability: {confidence: 0.9, samples: 1, duty_h_per_day: 20}
