# The UR5 spacecraft of ur5_spacecraft.yaml with a pointing limit of the base: an antenna along the base x axis
# must keep within 20 deg of an inertial direction halfway between the start's x axis (the base turned -30 deg
# about z) and the inertial x axis, so a 30 deg arm-only turn about base z back to the identity
# (`ffsr reorient configs/ur5_spacecraft_pointing.yaml --to-quat 0 0 0 1`) starts and ends 5 deg inside the
# cone and must not let the base wobble out of it on the way (tests/test_reorient.py).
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
  quaternion: [0.0, 0.0, -0.2588190, 0.9659258]   # the base turned -30 deg about its z axis
  # A redundant arm has a continuum of IK solutions: the one nearest this posture [rad] is used, at the start
  # and at a reorientation's target alike, so a 30 deg turn needs a small joint motion (ur5_spacecraft.yaml's
  # first-found solutions lie 2.3 rad apart in q1 for the identity and its 30 deg turn; this start keeps q1
  # clear of the IK's wrap at ±π on the way).
  q: [-2.42, -2.21, -1.045, -2.949, 2.92, -2.584]
scan:
  samples: 256
pointing:
  - name: antenna
    body_axis: [1, 0, 0]           # in the base frame
    toward: [0.9659258, -0.2588190, 0.0]  # inertial: -15 deg about z from x, halfway
    within_deg: 20                 # keep-in cone [deg]
