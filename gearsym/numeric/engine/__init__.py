"""The engine: propagator tables, the compiled exact-switching kernels (one and n coordinates), the batched flow and period detection."""
