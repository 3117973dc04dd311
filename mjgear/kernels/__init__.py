"""The compiled hot path (numba): what runs at every step of a drop.

- :mod:`~mjgear.kernels.callback`: the control callback: the plastic hinge law, the dampers,
  the work ledger and the recorder's sample;
- :mod:`~mjgear.kernels.friction`: the bristle Coulomb law of the ground contacts;
- :mod:`~mjgear.kernels.loop`: the step loop (MuJoCo's step and the callback in one call);
- :mod:`~mjgear.kernels.native`: MuJoCo's C library from compiled code;
- :mod:`~mjgear.kernels.cache`: numba's disk cache, addressed by these sources' content.

This floor imports nothing else of mjgear but :mod:`mjgear.errors`. Importing it loads the
kernel modules inside :func:`~mjgear.kernels.cache.kernel_cache`; nothing compiles until a
kernel is first called (then from the cache when one matches).
"""

from __future__ import annotations

from mjgear.kernels import cache

with cache.kernel_cache():  # the compiled kernels' cache, addressed by their sources' content
    from mjgear.kernels import callback, friction, loop, native  # noqa: F401

__all__ = ["cache", "callback", "friction", "loop", "native"]
