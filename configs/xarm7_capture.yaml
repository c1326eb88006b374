# The xArm7 servicer of xarm7_spacecraft.yaml capturing a tumbling client with a pose task (issue 29): at the
# capture time the end-effector frame link_eef meets the grasp frame in position and orientation, and in linear
# and angular velocity. The grasp frame sits under the client's bottom face with its z axis into the client, so
# the tool points up at it. The grasp point passes 1.28-1.20 m from the chaser's CM between t = 20 s and 40 s
# (the arm reaches 0.36-1.75 m): the capture window.
base:
  name: servicer
  mass: 400.0                      # [kg]
  inertia: [150.0, 150.0, 150.0]   # [kg m²] a 1.5 m cube
  size: [1.5, 1.5, 1.5]            # visual box [m]
  mount:
    xyz: [0.0, 0.0, 0.75]          # [m]
    rpy: [0.0, 0.0, 0.0]           # [rad]
arm:
  urdf: example-robot-data:xarm7
  root_link: link_base
  end_effector: link_eef
path:                              # inertial frame, origin at the chaser's CM
  start: [0.4, 0.15, 0.95]         # where the end-effector waits at rest [m]
  end: [0.25, 0.13, 1.2]           # the grasp point in the middle of the window (t = 30 s) [m]
  duration: 30.0                   # [s]
  orientation: hold                # a pose task: the end-effector's orientation is part of the task
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: manipulability
  margin: 0.005
redundancy:
  start: max_measure
  null_space: climb
  gain: 0.5
initial:
  quaternion: [0.0, 0.0, 0.0, 1.0]
scan:
  samples: 256
target:                            # a 200 kg client in a slow tumble
  name: client
  mass: 200.0                      # [kg]
  inertia: [30.0, 0.0, 0.0, 25.0, 0.0, 20.0]   # ixx ixy ixz iyy iyz izz [kg m²]
  position: [0.45, 0.1, 1.75]      # CM at t = 0 [m]
  quaternion: [0, 0, 0, 1]
  velocity: [-0.002, -0.001, -0.004]   # [m/s]
  angular_velocity_deg_s: [0.5, 0.5, 2.0]   # body rates at t = 0
  grasp: {position: [0, 0, -0.45], rpy: [0, 0, 0]}   # under the bottom face, z into the client
capture:                           # ffsr capture: the capture times scanned, and how the best is chosen
  window: [20.0, 40.0]             # [T_min, T_max] [s]
  samples: 64                      # values of T
  objective: margin                # margin | base_rate | impulse
