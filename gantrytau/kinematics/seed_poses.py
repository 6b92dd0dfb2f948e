"""The seed's test poses (X, Y, Z, alpha, gamma): its home pose and the poses of its two
simulations (section 2.2.4), which the demo, the drawings and MuJoCo's check solve."""

SEED_POSES = (
    ("home pose (seed ch. 4 and Appendix C)", (0.6542, 0.7964, 1.0886, 0.0, 0.0)),
    ("Simulation 1 (seed 2.2.4)", (1.2, 0.8, 1.0, 0.0, 0.0)),
    ("Simulation 2 (seed 2.2.4, erratum 4)", (1.2, 0.8, 1.0, 0.2, 0.6)),
)
