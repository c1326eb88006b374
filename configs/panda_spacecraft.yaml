# A Franka Panda (example-robot-data, 7 joints) mounted on the top face of a 120 kg cubic spacecraft.
# Its gripper fingers (prismatic) are frozen. The task is a 3-D position path: S is 3×7, the rates are the
# minimum-norm solution and the measure is the manipulability sqrt(det(S Sᵀ)).
base:
  name: spacecraft
  mass: 120.0                      # [kg]
  inertia: [20.0, 20.0, 20.0]      # [kg m²] a 1 m cube
  size: [1.0, 1.0, 1.0]            # visual box [m]
  mount:
    xyz: [0.0, 0.0, 0.5]           # [m] panda_link0 on the top face
    rpy: [0.0, 0.0, 0.0]           # [rad]
arm:
  urdf: example-robot-data:panda
  end_effector: panda_hand_tcp
  locked_joints: [panda_finger_joint1, panda_finger_joint2]   # closed gripper
path:                              # inertial frame, origin at the system CM
  start: [0.45, 0.1, 1.0]          # [m]
  end: [0.3, -0.25, 0.85]          # [m], a 0.41 m move
  duration: 20.0                   # [s]
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: manipulability
  margin: 0.01                     # S0 on the manipulability scale; below the smallest start value of the 256-sample scan
initial:
  quaternion: [0.0, 0.0, 0.0, 1.0]
  # A posture to start near (a redundant arm has a continuum of solutions): the Panda's "ready" pose. The
  # first solution found from no posture drives joint 1 past its limit along this path.
  q: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
scan:
  samples: 256
