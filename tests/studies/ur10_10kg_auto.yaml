# Issue 15's second case, written from its description as a user would: a UR10 (the
# example-robot-data URDF as shipped) with a 10 kg steel block whose CoM is 8 cm off the flange
# axis and 5 cm out along it, t_f = 2 s, on the floor with 2 cm clearance; control_points left
# to its default (auto). The issue saw `found` at m = 20 with a wrist gearbox it did not name;
# robots/ur10.yaml assumes CSF-17 wrists (rated 31 N m).
name: ur10_10kg_auto
robot:
  file: ../../robots/ur10.yaml
  payload:
    parent_link: tool0
    p_m: [0, 0, 0]
    mass_kg: 10.0
    com_m: [0.08, 0, 0.05]
    # 16 x 10 x 8 cm block about its CoM (steel: 10 kg needs ~1270 cm^3): m/12 (b^2 + c^2), ...
    inertia_kgm2: {Ixx: 0.0136667, Iyy: 0.0266667, Izz: 0.0296667, Ixy: 0, Ixz: 0, Iyz: 0}
    shape: {box_m: [0.16, 0.10, 0.08]}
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
