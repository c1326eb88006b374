# Capture and berthing: example1_capture.yaml, then the stack brings the target to a berthing point on the chaser.
# Capture of a target spinning in the plane by Example 1's planar 2-dof robot (Nanos & Papadopoulos, Table I).
# The target drifts toward the chaser and spins at 2 deg/s about z; its grasp point, on its -x face, passes
# 2.4-2.0 m from the chaser's CM between t = 20 s and 40 s (the arm reaches 0.39-3.18 m): the capture window.
robot:
  urdf: ../robots/planar_2dof.urdf
  end_effector: ee
path:
  start: [2.0, 0.0]     # where the end-effector waits at rest [m], inertial frame, origin at the chaser's CM
  end: [2.1, 0.4]       # the grasp point in the middle of the window (t = 30 s) [m]
  duration: 30.0        # [s]
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: augmented    # det A = the paper's S(q1, q2) of eq (12)
  margin: 5.0
initial:
  theta0_deg: 10
  branch: ["q2 > 0"]
target:
  name: client
  mass: 100.0                          # [kg]
  inertia: [8, 0, 0, 10, 0, 12]        # ixx ixy ixz iyy iyz izz [kg m²]; z is a principal axis (planar)
  position: [3.2, 0.5]                 # CM at t = 0 [m] (z = 0: the robot's plane)
  quaternion: [0, 0, -0.41469, 0.90996]   # turned by -49 deg about z: the grasp faces the chaser at t = 30 s
  velocity: [-0.02, 0.0]               # [m/s]
  angular_velocity_deg_s: [0, 0, 2.0]  # spin about z only
  grasp: {position: [-0.5, 0, 0], rpy: [0, 0, 0]}
capture:                           # ffsr capture: the capture times scanned, and how the best is chosen
  window: [20.0, 40.0]             # [T_min, T_max] [s]
  samples: 64                      # values of T
  objective: margin                # margin | base_rate | impulse
  berth:                           # after the braking: a path in the chaser's BASE frame (it moves with the base)
    path:                          # any path: section; points [m] relative to the base, in base coordinates
      start: braking               # wherever the braking leaves the end-effector (or a point within 1 mm of it)
      end: [1.5, 1.0]              # the berthing point, a fixture on the chaser
      duration: 20.0               # [s], rest to rest
