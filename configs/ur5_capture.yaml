# The UR5 spacecraft of ur5_spacecraft.yaml capturing a client that tumbles in 3-D (issue 29). The grasp point,
# on the client's bottom face, passes 1.14-0.99 m from the chaser's CM between t = 20 s and 40 s (the arm reaches
# 0.02-1.43 m): the capture window.
base:
  name: spacecraft
  mass: 150.0                      # [kg]
  inertia: [25.0, 25.0, 25.0]      # [kg m²] a 1 m cube: m (a² + b²) / 12
  size: [1.0, 1.0, 1.0]            # visual box [m]
  mount:                           # the UR5's base_link on the top face
    xyz: [0.0, 0.0, 0.5]           # [m]
    rpy: [0.0, 0.0, 0.0]           # [rad]
arm:
  urdf: example-robot-data:ur5
  root_link: base_link             # below the URDF's massless 'world' link
  end_effector: tool0
path:                              # inertial frame, origin at the chaser's CM
  start: [0.6, 0.1, 0.7]           # where the end-effector waits at rest [m]
  end: [0.55, 0.12, 0.9]           # the grasp point in the middle of the window (t = 30 s) [m]
  duration: 30.0                   # [s]
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: manipulability
  margin: 0.005
initial:
  quaternion: [0.0, 0.0, 0.0, 1.0]
scan:
  samples: 256
target:                            # a 60 kg client tumbling in 3-D, drifting toward the chaser
  name: client
  mass: 60.0                       # [kg]
  inertia: [6.0, 0.3, 0.0, 5.0, 0.0, 4.0]   # ixx ixy ixz iyy iyz izz [kg m²]
  position: [0.8, 0.15, 1.35]      # CM at t = 0 [m]
  quaternion: [0, 0, 0, 1]
  velocity: [-0.004, 0.0, -0.006]  # [m/s]
  angular_velocity_deg_s: [0.5, 1.0, 4.0]   # body rates at t = 0: a nutating tumble
  grasp: {position: [0, 0, -0.3], rpy: [0, 0, 0]}   # the middle of its bottom face
capture:                           # ffsr capture: the capture times scanned, and how the best is chosen
  window: [20.0, 40.0]             # [T_min, T_max] [s]
  samples: 64                      # values of T
  objective: margin                # margin | base_rate | impulse
