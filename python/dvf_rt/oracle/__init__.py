"""Independent numpy oracles of the C++ core: what the tests check it against and what the
benchmarks time it against. Nothing here calls dvf_rt.core."""
