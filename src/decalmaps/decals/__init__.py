"""The paper's method on the CPU: the parametrization (numpy twin of ``render/wgsl/param.wgsl``),
decal placement, Poisson-disk sampling, the sub-layer split (Algorithm 1), decal maps and glyphs.

Imports ``core`` only; never the GPU side.
"""
