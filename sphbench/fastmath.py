"""Fast-math flag sets for numba that keep its on-disk cache valid across processes."""


class FastMathFlags(set):
    """A set of fast-math flags that prints in sorted order. numba writes the flags
    into its cache entries as ``str(set)``, whose order follows the per-process string
    hash: with a plain set a second process would look for the cached machine code
    under another name and compile again (5.9 s instead of 0.3 s, measured)."""

    def __repr__(self):
        return "{" + ", ".join(repr(f) for f in sorted(self)) + "}"

    __str__ = __repr__


# The flags of the pair loops (sphbench.stack explains them; contact.py's loops use them too)
PAIR_FASTMATH = FastMathFlags({"reassoc", "contract", "arcp", "nsz"})
