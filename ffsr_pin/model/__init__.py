"""The free-floating robot and the terms of its momentum (section II of the paper).

- :mod:`.robot`: a Pinocchio model with a free-flyer root from a URDF, its end-effector frame, planar or spatial;
- :mod:`.mount`: an arm URDF mounted on a spacecraft base of the configuration (the composed robot);
- :mod:`.urdf_check`: the strict reading of URDF numbers that urdfdom would silently take as 0;
- :mod:`.attitude`: Euler parameters ``[e1, e2, e3, n]`` (Pinocchio's x, y, z, w), R0, eq (9), θ0;
- :mod:`.momentum`: 0D, 0Dq, 0J11, 0J12 (eqs 1–2), A (eq 5), the generalized Jacobian S (eq 7), the rates (eq 8);
- :mod:`.measures`: the singularity measures, one file each (det A, det S, the in-plane S, manipulability);
- :mod:`.reach`: the end-effector's distances from the CM that the arm can take;
- :mod:`.so3`: grids, rotation vectors and products on SO(3) (the attitudes a spatial scan samples);
- :mod:`.linalg`: closed-form determinants and inverses of the tiny matrices above.
"""
