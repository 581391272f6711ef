"""Same-body neighbour counts of the block's top particles under the indenter's axis, frame by
frame, from a stored run of hertz_sphere (or any case with a block and an indenter): what the
3D surface flags read (physics/contact.py, SURFACE_KEEP). With the axis particle's height and
the block's largest speed, it shows when a pressed face particle's count passes the keep.

    python benchmarks/hertz_flags.py results/hertz_sphere/thesis-*/run.nc
    python benchmarks/hertz_flags.py RUN.nc --block block --indenter indenter --frames 16
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--block", default="block")
    ap.add_argument("--indenter", default="indenter")
    ap.add_argument("--frames", type=int, default=0, help="the first this many frames (0: all)")
    a = ap.parse_args()

    from sphbench import neighbours
    from sphbench.physics.contact import SURFACE_KEEP, full_count
    from sphbench.store import read

    ds = read(Path(a.run))
    names = list(ds.attrs["body_names"])
    body = ds.body.values
    blk = np.flatnonzero(body == names.index(a.block))
    ind = body == names.index(a.indenter)
    x0 = ds.position.values[0]
    apex = x0[ind][np.argmin(x0[ind, 2])]
    # the block's particle on the axis in its top layer, and that layer's 5 x 5 around it
    ztop = x0[blk, 2].max()
    near = (np.abs(x0[blk, 0] - apex[0]) < 2.1) & (np.abs(x0[blk, 1] - apex[1]) < 2.1)
    ring = np.flatnonzero(near & (np.abs(x0[blk, 2] - ztop) < 1e-9))
    axis = ring[np.argmin(np.hypot(x0[blk[ring], 0] - apex[0], x0[blk[ring], 1] - apex[1]))]
    h = float(ds.attrs["h"])
    full = full_count(3, h / float(ds.attrs["spacing"]))
    print(f"{a.run}: full count {full}, keep {SURFACE_KEEP * full:.1f}; axis particle {blk[axis]} at {x0[blk[axis]]}")
    print("  time   count(axis)  counts(5x5 top)  z(axis)   block's largest speed")
    one = np.zeros(len(blk), np.int64)
    nf = ds.sizes["time"] if a.frames <= 0 else min(a.frames, ds.sizes["time"])
    for k in range(nf):
        x = ds.position.values[k][blk]
        cnt = neighbours.counts(x, one, np.ones((1, 1), bool), 2.0 * h)
        sp = np.linalg.norm(ds.velocity.values[k][blk], axis=1).max()
        print(f"  {float(ds.time.values[k]):6.0f}  {cnt[axis]:11d}  {cnt[ring].min():6d}-{cnt[ring].max():<6d}  "
              f"{x[axis, 2]:8.3f}  {sp:10.4f}")


if __name__ == "__main__":
    main()
