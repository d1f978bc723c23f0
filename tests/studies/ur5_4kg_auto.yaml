# Issue 15's first case, written from its description as a user would: a UR5 with a 4 kg
# steel block whose CoM is 3 cm off the flange axis and 6 cm out along it, t_f = 2 s, on the
# floor with 2 cm clearance and the maker's SRDF; control_points left to its default (auto).
# At m = 10 both objectives were `not found` (positive directional derivative for linesearch).
name: ur5_4kg_auto
robot:
  file: ../../robots/ur5.yaml
  payload:
    parent_link: tool0
    p_m: [0, 0, 0]
    mass_kg: 4.0
    com_m: [0.03, 0, 0.06]
    # 10 x 10 x 5 cm block about its CoM: m/12 (b^2 + c^2), ...
    inertia_kgm2: {Ixx: 0.0041667, Iyy: 0.0041667, Izz: 0.0066667, Ixy: 0, Ixz: 0, Iyz: 0}
    shape: {box_m: [0.10, 0.10, 0.05]}
workcell: {floor_z_m: 0.0, clearance_m: 0.02}
joints:
  - {name: shoulder_pan_joint, start_deg: -90, end_deg: 90}
  - {name: shoulder_lift_joint, start_deg: -110, end_deg: -70}
  - {name: elbow_joint, start_deg: 100, end_deg: 60}
  - {name: wrist_1_joint, start_deg: -80, end_deg: -110}
  - {name: wrist_2_joint, start_deg: -90, end_deg: -60}
  - {name: wrist_3_joint, start_deg: -90, end_deg: 90}
motion:
  cycle_times_s: [2]
  dt_s: 0.01
  objectives: [equalize, shortest]
reliability: {confidence: 0.9, samples: 1, duty_h_per_day: 20}
