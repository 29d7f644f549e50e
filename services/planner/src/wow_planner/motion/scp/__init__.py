"""Sequential convex programming for collision-free transitions, solved with OSQP.

Each iteration linearises ‖p_i[k] − p_j[k]‖ ≥ R as separating hyperplanes around the previous iterate and
splits every hyperplane between the two vessels (each keeps R/2 to its side of the midpoint). The vessels'
QPs are then independent, so the whole fleet is one block-diagonal QP whose matrices are built once and
only updated: decentralised SCP, where only pairs that come near each other add constraints.
"""
