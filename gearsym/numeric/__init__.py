"""Numeric layer in four parts: the engine, maps and orbits, sweeps, and the independent references.

``engine`` (propagator tables, exact-switching kernels, the batched flow) -> ``maps`` (Poincaré
maps, shooting and Floquet multipliers, continuation, Lyapunov spectra, attractors) -> ``sweeps``
(bifurcation diagrams, 2-D maps, frequency responses, executors and checkpoints); ``reference``
(the SciPy event-driven baseline, the mpmath Taylor reference, the peer integrators) imports none
of the other three.  The modules at this level (``checks``, ``analysis_checks``,
``discontinuity``, ``impacts``) and the ``bench`` package are the cross-checks and measurements
that combine all four.  ``tests/test_architecture.py`` enforces this order on the imports.
"""
