events:
- time: 0.15
  part: l_ankle
  kind: make
  surface: floor
- time: 0.16666666666666666
  part: r_wrist
  kind: make
  surface: r_hold1
- time: 0.95
  part: r_ankle
  kind: make
  surface: step1
- time: 1.0
  part: l_wrist
  kind: make
  surface: l_hold1
- time: 1.0666666666666667
  part: l_ankle
  kind: break
  surface: floor
- time: 1.4
  part: r_wrist
  kind: break
  surface: r_hold1
- time: 1.95
  part: l_ankle
  kind: make
  surface: step2
- time: 2.033333333333333
  part: r_ankle
  kind: break
  surface: step1
- time: 2.1666666666666665
  part: l_wrist
  kind: break
  surface: l_hold1
- time: 2.4
  part: r_wrist
  kind: make
  surface: r_hold2
- time: 2.8
  part: r_ankle
  kind: make
  surface: step3
- time: 3.0
  part: l_ankle
  kind: break
  surface: step2
- time: 3.3
  part: l_wrist
  kind: make
  surface: l_hold2
- time: 3.466666666666667
  part: l_ankle
  kind: make
  surface: step3
