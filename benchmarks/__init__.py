"""Benchmarks of the skillpaper engine (``python -m benchmarks``).

:mod:`benchmarks.reference` is a plain-Python reference of Q-learning and of the proposed
method (Sec. III, Algorithm 1); :mod:`benchmarks.run` times it against the engine, measures
the worker speed-up, numba's compile time, growth with the protocol and room sizes, and the
memory of the full protocol of Sec. IV-B, and checks the targets of the performance issue.
"""
