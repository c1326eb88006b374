# A capture campaign on Example 1's robot (configs/example1_capture.yaml): how the capture of the client depends on
# its spin rate. Each case runs the capture window (64 capture times x 8 initial attitudes) as ffsr capture does.
# Run: ffsr campaign configs/campaign_capture.yaml --db capture_study.sqlite --html capture_study.html
description: example1_capture's client spinning at four rates about z
configuration: example1_capture.yaml   # its target: and capture: sections are the base
samples: 8                             # initial attitudes per capture time (theta0 grid)
axes:
  target:                              # each entry replaces these keys of target: (name: labels the case)
    - {name: 0.5 deg/s, angular_velocity_deg_s: [0, 0, 0.5]}
    - {name: 2 deg/s, angular_velocity_deg_s: [0, 0, 2.0]}
    - {name: 4 deg/s, angular_velocity_deg_s: [0, 0, 4.0]}
    - {name: 8 deg/s, angular_velocity_deg_s: [0, 0, 8.0]}
