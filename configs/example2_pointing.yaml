# Example 2 of Nanos & Papadopoulos (the spatial 3-dof system of Table II) with a pointing limit of the base:
# an antenna along the base z axis must keep within 60 deg of the Earth direction for the whole motion. It
# leaves out most of the attitudes that Example 2 alone admits, but not all: `ffsr plan` recommends one that keeps it.
robot:
  urdf: ../robots/spatial_3dof.urdf
  end_effector: ee
path:
  start: [1.0, 0.0, 0.0]        # A [m]
  end: [-0.5, 0.8, 0.3317]      # B [m]
  duration: 200.0               # t_fin [s]
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: in_plane             # the paper's S of eq (34): det of the in-plane block of A
  margin: -5.0                  # S0 = -5
initial:
  # The paper's initial attitude. It reaches B free of singularities, but its tangency is approximate: S_in
  # peaks at -4.975, just inside S0 = -5, so `follow` reports "reached, but inside the margin". `ffsr plan`
  # finds the exact tangent start, ~0.9 deg away, [0.0367, -0.3687, -0.3638, -0.8546], which is admissible.
  quaternion: [0.0431, -0.3657, -0.3598, -0.8573]
  # The paper's labelling: end-effector on the +u side of joint 1's axis, elbow q3 < 0.
  branch: ["q3 < 0", "cos(q2) + cos(q2 + q3) > 0"]
scan:
  samples: 4096
plan:
  # (q1, q2) [rad] at which eq (34) gives q3 on the margin surface and eq (36) the tangent attitudes:
  # the paper's point, then a few more azimuths and elevations along the boundary.
  q1: [0.1, 1.2, -1.0]
  q2: [2.3, 1.6]
pointing:
  - name: antenna
    body_axis: [0, 0, 1]          # in the base frame
    toward: [0.6, 0.3, 0.75]      # the Earth direction, inertial frame (normalised)
    within_deg: 60                # keep-in cone [deg]
