# The UR5 on its spacecraft (see ur5_spacecraft.yaml) with a 6-D task: the end-effector moves along the same
# straight line while its orientation is held. The generalized Jacobian S is then 6×6 (square), and the
# measure is det S.
base:
  name: spacecraft
  mass: 150.0                      # [kg]
  inertia: [25.0, 25.0, 25.0]      # [kg m²] a 1 m cube
  size: [1.0, 1.0, 1.0]            # visual box [m]
  mount:
    xyz: [0.0, 0.0, 0.5]           # [m]
    rpy: [0.0, 0.0, 0.0]           # [rad]
arm:
  urdf: example-robot-data:ur5
  root_link: base_link
  end_effector: tool0
path:                              # inertial frame, origin at the system CM
  start: [0.6, 0.1, 0.7]           # [m]
  end: [0.35, -0.25, 0.85]         # [m]
  duration: 20.0                   # [s]
  orientation: hold                # the end-effector keeps its inertial orientation of A
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: generalized_jacobian    # det S, S 6×6
  margin: 0.001
initial:
  quaternion: [0.0, 0.0, 0.0, 1.0]
scan:
  samples: 256
