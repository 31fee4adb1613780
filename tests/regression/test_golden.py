"""The engine against golden observables of the engine before the speed work.

The golden files (golden_cases.py; the scalar engine of commit ae6b2bd, reproduced bit for
bit by the engine of commit 3fb2372, which added ``early_positions``) hold the
observables every 250 steps, the positions every 250 steps up to step 1000, and the
final state of six short dense runs: Gear (5- and 4-value) and Verlet, both lever arms,
clipped normal forces, and capillary bridges.

Since the speed issue (13) the engine may do the law's arithmetic differently (1/k_t
multiplied instead of divided, ...): round-off-level changes, the same in every
instruction-set copy. A dense frictional packing amplifies them: measured against these
files, a change of one ulp per step grows about tenfold every 250 steps (5 tau_c), to
at most 2e-12 d in position by step 1000 and to 1e-7..2e-2 d by step 4000. So:
- up to step 1000 the positions agree within 1e-10 d and the observables within 1e-8
  relative (50x the measured growth: a real change of the law, of a sum's order or of
  the integrator moves them by far more within the first steps);
- at step 4000 only the physics agrees: |dZ| <= 0.1 (measured 0.03 at most) and Pi
  within 2 % (measured 0.23 %).
"""

from __future__ import annotations

import numpy as np
import pytest

from .golden_cases import EARLY, EVERY, GOLDEN_DIR, SCALARS, cases, record


@pytest.mark.parametrize("name", sorted(cases()))
def test_matches_golden_observables_to_round_off(name: str) -> None:
    golden = np.load(GOLDEN_DIR / f"{name}.npz")
    now = record(cases()[name])
    np.testing.assert_allclose(
        now["early_positions"], golden["early_positions"], rtol=0, atol=1e-10
    )
    early = EARLY // EVERY
    g, n = golden["scalars"][:early], now["scalars"][:early]
    np.testing.assert_allclose(n, g, rtol=1e-8, atol=1e-14, err_msg=f"{SCALARS} up to step {EARLY}")
    z, pi = SCALARS.index("Z"), SCALARS.index("Pi")
    assert abs(now["scalars"][-1, z] - golden["scalars"][-1, z]) <= 0.1
    assert now["scalars"][-1, pi] == pytest.approx(golden["scalars"][-1, pi], rel=2e-2)
