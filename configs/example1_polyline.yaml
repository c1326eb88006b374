# Example 1's planar 2-dof system (Table I) on a polyline through a waypoint.
robot:
  urdf: ../robots/planar_2dof.urdf
  end_effector: ee
path:
  type: polyline        # straight segments, at rest at each waypoint (the duration split by segment length)
  points: [[1.9, 0.3], [0.4, 0.6], [-0.6, 1.6]]   # [m], inertial frame, origin at the system CM
  duration: 10.0        # [s], quintic rest-to-rest law (eq 31); does not change the DS with zero momentum
momentum: [0.0, 0.0, 0.0]
singularity:
  measure: augmented    # det A = the paper's S(q1, q2) of eq (12)
  margin: 5.0           # S0 = 5 (about 3.3 % of S_max)
initial:
  theta0_deg: 10        # an admissible start (Fig. 6); theta0 = 150 meets a DS (Fig. 5)
  branch: ["q2 > 0"]    # the paper's elbow branch (S > 0 at A)
scan:
  samples: 720
