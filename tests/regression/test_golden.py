"""The optimised engine against golden observables of the engine before the speed work.

The golden files (golden_cases.py, commit ae6b2bd) hold the observables every 250 steps
and the final state of four short dense runs: Gear and Verlet, both lever arms, dry and
wet. The speed work keeps every floating-point operation of the contact law and the
integrators, and sums each disk's forces in the same order, so the runs agree to the
last bit; the tolerances allow round-off (1e-9 relative after 4000 steps) in case a
future change re-orders a sum, which a chaotic dense packing amplifies ~1e3-fold over
80 tau_c.
"""

from __future__ import annotations

import numpy as np
import pytest

from .golden_cases import GOLDEN_DIR, SCALARS, cases, record


@pytest.mark.parametrize("name", sorted(cases()))
def test_matches_golden_observables(name: str) -> None:
    golden = np.load(GOLDEN_DIR / f"{name}.npz")
    now = record(cases()[name])
    for key in ("positions", "velocities", "angular_velocities", "forces"):
        scale = max(1.0, float(np.max(np.abs(golden[key]))))
        np.testing.assert_allclose(now[key], golden[key], rtol=0, atol=1e-9 * scale, err_msg=key)
    for k, name_k in enumerate(SCALARS):
        np.testing.assert_allclose(
            now["scalars"][:, k], golden["scalars"][:, k], rtol=1e-9, atol=1e-12, err_msg=name_k
        )
