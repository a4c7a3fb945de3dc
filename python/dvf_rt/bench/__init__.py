"""dvf-rt bench: every figure beside a baseline measured in the same run (docs/benchmarks.md).

core: the C++ suite (dvf-rt-bench) and its Pinocchio counterpart; baselines: the numpy and
scipy ones timed in Python; system: the daemon's latencies, replay speed, memory and the
parallel sweep; report: the terminal table and the markdown page."""
