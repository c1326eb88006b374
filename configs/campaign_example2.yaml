# A small study on Example 2's robot (the spatial 3-dof system of Table II): which initial base attitudes let
# the end-effector follow each of two paths from A when the system carries an angular momentum h_CM.
# Run: ffsr campaign configs/campaign_example2.yaml --db example2_study.sqlite --plot example2_study.png
description: Example 2's robot, two paths from A, four momenta h_CM
configuration: example2.yaml     # the base configuration (measure in_plane, S0 = -5, the paper's branch)
samples: 256                     # attitudes per case, a super-Fibonacci grid on SO(3)
chunk: 64                        # attitudes per task
axes:
  path:                          # each entry replaces path: (inertial frame, origin at the CM) [m], [s]
    - {name: paper A-B, start: [1.0, 0.0, 0.0], end: [-0.5, 0.8, 0.3317], duration: 200.0}
    - {name: low, start: [1.0, 0.0, 0.0], end: [-0.3, 0.9, -0.2], duration: 150.0}
  momentum:                      # h_CM [N m s], inertial frame
    - [0.0, 0.0, 0.0]
    - [0.0, 0.0, 2.0]
    - [0.0, 0.0, -2.0]
    - [2.0, 0.0, 0.0]
