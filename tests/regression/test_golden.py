"""The engine against golden observables of the engine before the speed work.

The golden files (golden_cases.py; the scalar engine of commit ae6b2bd, reproduced bit for
bit by the engine of commit 3fb2372, which added ``early_positions``) hold the
observables every 250 steps, the positions every 250 steps up to step 1000, and the
final state of six short dense runs: Gear (5- and 4-value) and Verlet, both lever arms,
clipped normal forces, and capillary bridges.

Since the speed issue (13) the engine may do the law's arithmetic differently (1/k_t
multiplied instead of divided, fused multiply-adds): round-off-level changes, the same in
every instruction-set copy. A dense frictional packing amplifies them. With the law's
23 fused multiply-adds per pair (each rounds once where a product and a sum rounded
twice) the positions differ from these files by at most 6e-12 d at step 1000
(verlet_clip_normal; the others 6e-13..3e-12). So:
- up to step 1000 the positions agree within 1e-10 d and the observables within 1e-8
  relative (15x the measured difference: a real change of the law, of a sum's order or
  of the integrator moves them by far more within the first steps);
- at step 4000 the trajectories have decorrelated, and only the physics agrees, within
  the spread round-off itself produces. Runs of one case started 1e-12 d apart
  (golden_cases.py --spread 16 1e-12, the size of the step-1000 difference) end with Z
  spread by a standard deviation of 0.04..0.11 and Pi by 0.9..4.2 %. The bounds are
  about four of the largest: |dZ| <= 0.5 and Pi within 20 % (measured against these
  files: |dZ| <= 0.09, Pi within 2.9 %).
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
    assert abs(now["scalars"][-1, z] - golden["scalars"][-1, z]) <= 0.5
    assert now["scalars"][-1, pi] == pytest.approx(golden["scalars"][-1, pi], rel=0.2)
