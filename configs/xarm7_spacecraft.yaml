# A UFactory xArm7 (example-robot-data, 7 joints) on the top face of a 400 kg cubic servicer. The task is a 3-D
# position path, so the generalized Jacobian S is 3×7: the arm has a 4-dimensional self-motion at every path point,
# which redundancy: uses (the defaults, written out): the start at A climbs the manipulability along it, and the
# null-space term keeps climbing it along the path.
base:
  name: servicer
  mass: 400.0                      # [kg]
  inertia: [150.0, 150.0, 150.0]   # [kg m²] a 1.5 m cube: m (a² + b²) / 12
  size: [1.5, 1.5, 1.5]            # visual box [m]
  mount:                           # the xArm7's link_base on the top face
    xyz: [0.0, 0.0, 0.75]          # [m]
    rpy: [0.0, 0.0, 0.0]           # [rad]
arm:
  urdf: example-robot-data:xarm7
  root_link: link_base             # below the URDF's massless 'world' link
  end_effector: link_eef
path:                              # inertial frame, origin at the system CM
  type: arc                        # the circle through start, via and end
  points: [[0.4, 0.15, 0.95], [0.3, -0.05, 1.05], [0.1, -0.3, 0.95]]   # [m]
  duration: 20.0                   # [s]
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: manipulability
  margin: 0.005                    # S0 on the manipulability scale, about 7 % of the median start value (0.07) of
                                   # the 256-sample scan: below it the minimum-norm rates per metre of path are
                                   # about 14x a typical start's, a motion that grazes a DS (0.02 is the raised margin
                                   # the README's redundancy fractions use, as 0.03 is the UR5's)
redundancy:
  start: max_measure               # max_measure | nearest | first
  null_space: climb                # climb | none
  gain: 0.5                        # the null-space joint rate is at most half the task's
initial:
  quaternion: [0.0, 0.0, 0.0, 1.0]
scan:
  samples: 256
