# Issue 15's fourth case, written from its description as a user would: a UR5 without payload,
# t_f = 4 s, on the floor with 2 cm clearance and the maker's SRDF; control_points left to its
# default (auto). Poses as in studies/ur5_payload.yaml.
name: ur5_bare_auto
robot:
  file: ../../robots/ur5.yaml
workcell: {floor_z_m: 0.0, clearance_m: 0.02}
joints:
  - {name: shoulder_pan_joint, start_deg: -90, end_deg: 90}
  - {name: shoulder_lift_joint, start_deg: -110, end_deg: -70}
  - {name: elbow_joint, start_deg: 100, end_deg: 60}
  - {name: wrist_1_joint, start_deg: -80, end_deg: -110}
  - {name: wrist_2_joint, start_deg: -90, end_deg: -60}
  - {name: wrist_3_joint, start_deg: -90, end_deg: 90}
motion:
  cycle_times_s: [4]
  dt_s: 0.01
  objectives: [equalize, shortest]
reliability: {confidence: 0.9, samples: 1, duty_h_per_day: 20}
