"""Fast-math flag sets for numba that keep its on-disk cache valid across processes."""


class FastMathFlags(set):
    """A set of fast-math flags that prints in sorted order. numba writes the flags
    into its cache entries as ``str(set)``, whose order follows the per-process string
    hash, so with a plain set a second process found the cached machine code under
    another name and compiled again (5.9 s instead of 0.3 s, measured)."""

    def __repr__(self):
        return "{" + ", ".join(repr(f) for f in sorted(self)) + "}"

    __str__ = __repr__
