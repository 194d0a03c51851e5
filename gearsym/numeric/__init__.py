"""Numeric layer: propagator engine, Poincaré maps, orbits, Lyapunov exponents, sweeps."""
