# A UR5 (example-robot-data, 6 joints) mounted on the top face of a 150 kg cubic spacecraft.
# The task is a 3-D position path, so the generalized Jacobian S is 3×6 (a redundant arm): the rates are
# S's minimum-norm solution and the measure is the manipulability sqrt(det(S Sᵀ)).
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
path:                              # inertial frame, origin at the system CM
  start: [0.6, 0.1, 0.7]           # [m]
  end: [0.35, -0.25, 0.85]         # [m], a 0.45 m move
  duration: 20.0                   # [s]
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: manipulability
  margin: 0.005                    # S0 on the manipulability scale; below the smallest start value of the 256-sample scan
initial:
  quaternion: [0.0, 0.0, 0.0, 1.0]
  # No branch condition: a redundant arm has a continuum of solutions; the first one found is used.
scan:
  samples: 256
