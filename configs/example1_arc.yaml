# Example 1's planar 2-dof system (Table I) on an arc from A = (2, 0) through (0.5, 0.5) to B = (-1, 1.5).
robot:
  urdf: ../robots/planar_2dof.urdf
  end_effector: ee
path:
  type: arc             # the circle through [start, via, end], from start through via to end
  points: [[2.0, 0.0], [0.5, 0.5], [-1.0, 1.5]]   # [m], inertial frame, origin at the system CM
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
