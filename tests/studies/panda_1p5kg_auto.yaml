# Issue 15's third case, written from its description as a user would: a Panda with its hand,
# fingers locked, and a 1.5 kg block held on panda_hand (CoM 3 cm off the flange axis, 10 cm
# out along it), t_f = 2 s, on the floor with 2 cm clearance and the maker's SRDF;
# control_points left to its default (auto). Poses as in studies/panda_payload.yaml.
name: panda_1p5kg_auto
robot:
  file: ../../robots/panda.yaml
  payload:
    parent_link: panda_hand
    p_m: [0, 0, 0]
    mass_kg: 1.5
    com_m: [0.03, 0, 0.10]
    # 8 x 6 x 4 cm block about its CoM: m/12 (b^2 + c^2), ...
    inertia_kgm2: {Ixx: 0.00065, Iyy: 0.001, Izz: 0.00125, Ixy: 0, Ixz: 0, Iyz: 0}
    shape: {box_m: [0.08, 0.06, 0.04]}
workcell: {floor_z_m: 0.0, clearance_m: 0.02}
joints:
  - {name: panda_joint1, start_deg: -90, end_deg: 90}
  - {name: panda_joint2, start_deg: -30, end_deg: 30}
  - {name: panda_joint3, start_deg: 0, end_deg: 45}
  - {name: panda_joint4, start_deg: -150, end_deg: -60}
  - {name: panda_joint5, start_deg: 0, end_deg: 45}
  - {name: panda_joint6, start_deg: 60, end_deg: 150}
  - {name: panda_joint7, start_deg: -90, end_deg: 90}
motion:
  cycle_times_s: [2]
  dt_s: 0.01
  objectives: [equalize, shortest]
reliability: {confidence: 0.9, samples: 1, duty_h_per_day: 20}
