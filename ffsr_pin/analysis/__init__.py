"""What a set of initial attitudes gives along the path, and what the motion costs.

- :mod:`.classify`: one attitude, or a chunk with the batched engine: IK at A, follow, admissible or not;
- :mod:`.scan`: every attitude of a grid (θ0, or SO(3)) on every core, and the best sample;
- :mod:`.refine`: more samples where neighbours disagree, the Voronoi-weighted fraction, Wilson's interval;
- :mod:`.robustness`: the robustness radius δ of a start (every attitude tested within δ is admissible: sampled);
- :mod:`.workspace`: the path-independent and path-dependent workspaces (PIW / PDW, Fig. 4a);
- :mod:`.dynamics`: joint torques along the motion (eq 3, RNEA) and their forward-dynamics replay (ABA).
"""
