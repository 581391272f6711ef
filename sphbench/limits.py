"""The limits behind the stability verdicts, shared by the stability suite and the reports."""
from __future__ import annotations

ENERGY_GROWTH = 0.25  # (E - E0) / E0 above which energy has been made from nothing
LINEAR_DRIFT = 1e-10  # relative drift of the total linear momentum per step
ANGULAR_DRIFT = 0.10  # fraction of L0 lost or gained (keep >= 90% of L0)
FRACTURE_PAIRS = 0  # broken initial-neighbour pairs tolerated at the last frame
