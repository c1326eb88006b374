"""What a set of initial attitudes gives along the path.

- :mod:`.classify`: one attitude, or a chunk with the batched engine: IK at A, follow, admissible or not;
- :mod:`.scan`: every attitude of a grid (θ0, or SO(3)) on every core, and the best sample;
- :mod:`.refine`: more samples where neighbours disagree, the Voronoi-weighted fraction, Wilson's interval;
- :mod:`.robustness`: the robustness radius δ of a start (every attitude tested within δ is admissible: sampled);
- :mod:`.workspace`: the path-independent and path-dependent workspaces (PIW / PDW, Fig. 4a).

What the motion costs, joint torques (eq 3, RNEA) and their forward-dynamics replay (ABA), is :mod:`ffsr_pin.dynamics`;
``ffsr_pin.analysis.dynamics``, its home in 0.1.0, is a deprecated alias of it.
"""
