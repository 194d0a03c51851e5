"""Plotting layer (the only place matplotlib is imported).  Results never import this package.

Modules: ``style`` (shared look, atomic deterministic saving, labels and boundaries from the model), ``sweep`` (bifurcation diagrams,
heat maps), ``analysis`` (continuation, basins, grazing), ``paper`` (the reproduction figures).
"""
