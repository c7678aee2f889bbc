"""Research and case-study code outside the core: the paraboloid study, the benchmarks, the
dataset registry (pooch) and the readers of the case studies' data (Earth, reservoir)."""
