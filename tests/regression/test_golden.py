"""The optimised engine against golden observables of the engine before the speed work.

The golden files (golden_cases.py; the scalar engine of commit ae6b2bd) hold the
observables every 250 steps and the final state of six short dense runs: Gear (5- and
4-value) and Verlet, both lever arms, clipped normal forces, and capillary bridges. The speed work
keeps every floating-point operation of the contact law and of the integrators, and
sums each disk's forces in the same order, whichever path (SIMD kernel on any
instruction set, scalar loop, threads) runs; so the runs agree to the last bit, and
this test says so. A future change that re-orders a sum on purpose would have to
regenerate the files or relax this to a tolerance (a chaotic dense packing amplifies
round-off by orders of magnitude over these 80 tau_c).
"""

from __future__ import annotations

import numpy as np
import pytest

from .golden_cases import GOLDEN_DIR, SCALARS, cases, record


@pytest.mark.parametrize("name", sorted(cases()))
def test_matches_golden_observables_bit_for_bit(name: str) -> None:
    golden = np.load(GOLDEN_DIR / f"{name}.npz")
    now = record(cases()[name])
    for key in ("positions", "velocities", "angular_velocities", "forces"):
        np.testing.assert_array_equal(now[key], golden[key], err_msg=key)
    for k, name_k in enumerate(SCALARS):
        np.testing.assert_array_equal(now["scalars"][:, k], golden["scalars"][:, k], err_msg=name_k)
