"""Sweeps and their storage: bifurcation diagrams and maps, frequency responses, executors (processes, Dask), checkpoints."""
