obstacle:
  marker: table
  size:
  - 0.8
  - 1.0
  - 0.65
  offset:
  - 0.4
  - 0.0
  - -0.325
  floor_z: -0.65
marker_offsets:
  l_ankle: 0.068
  r_ankle: 0.068
  l_wrist: 0.03
  r_wrist: 0.03
  l_elbow: 0.02
  r_elbow: 0.02
  l_knee: 0.03
  r_knee: 0.03
subject_height: 1.75
leg_length: 0.9275
events:
- time: 0.0
  part: l_ankle
  kind: make
  surface: floor
- time: 0.0
  part: r_ankle
  kind: make
  surface: floor
- time: 2.2
  part: l_wrist
  kind: make
  surface: table
- time: 2.2
  part: r_wrist
  kind: make
  surface: table
- time: 4.4
  part: l_elbow
  kind: make
  surface: table
- time: 4.4
  part: r_elbow
  kind: make
  surface: table
- time: 5.4
  part: l_ankle
  kind: break
  surface: floor
- time: 6.6
  part: l_knee
  kind: make
  surface: table
- time: 7.6
  part: r_ankle
  kind: break
  surface: floor
- time: 8.8
  part: r_knee
  kind: make
  surface: table
- time: 9.8
  part: l_elbow
  kind: break
  surface: table
- time: 9.8
  part: l_wrist
  kind: break
  surface: table
- time: 11.0
  part: l_wrist
  kind: make
  surface: table
- time: 12.0
  part: r_elbow
  kind: break
  surface: table
- time: 12.0
  part: r_wrist
  kind: break
  surface: table
- time: 13.2
  part: r_wrist
  kind: make
  surface: table
