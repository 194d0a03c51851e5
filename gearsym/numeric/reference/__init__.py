"""The independent references: the SciPy event-driven baseline, the mpmath Taylor reference, the peer integrators."""
