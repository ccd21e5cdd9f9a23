"""The numba plumbing: the kernel cache, compile claims, packed arrays, borrowed kernels."""
