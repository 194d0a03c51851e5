"""Numeric layer in four parts: the engine, maps and orbits, sweeps, and the independent references.

``engine`` (propagator tables, exact-switching kernels, the batched flow) -> ``maps`` (Poincaré
maps, shooting and Floquet multipliers, continuation, Lyapunov spectra, attractors) -> ``sweeps``
(bifurcation diagrams, 2-D maps, frequency responses, executors and checkpoints); ``reference``
(the SciPy event-driven baseline, the mpmath Taylor reference, the peer integrators) imports none
of the other three.  The module at this level (``impacts``) and the ``bench`` package are the
measurements that combine all four; the checks of all four live above them, in
:mod:`gearsym.verification`.  ``tests/test_architecture.py`` enforces this order on the imports.
"""
