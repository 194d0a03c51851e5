"""Maps and orbits: Poincaré maps, shooting with Floquet multipliers, continuation, Lyapunov spectra, grazing orbits, attractors."""
