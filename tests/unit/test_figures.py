"""The figure style's parts (plot/style.py, plot/figures.py) on cases with known answers:
math-text numbers, the text-off-the-canvas check, the network's wall segments and
rattlers, where the anisotropy is undefined. The figures of a whole study are checked
in test_study.py (test_no_figure_text_leaves_the_canvas)."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from forcechain.config import Config  # noqa: E402
from forcechain.plot import style  # noqa: E402
from forcechain.plot.figures import (  # noqa: E402
    network_segments,
    rattlers,
    undefined_anisotropy,
)


@pytest.mark.parametrize(
    ("x", "text"),
    [
        (2.5e-5, r"2.5\times10^{-5}"),
        (1e-3, "10^{-3}"),
        (0.5, "0.5"),
        (2000.0, "2000"),
        (0.25, "0.25"),
    ],
)
def test_numbers_as_math_text(x: float, text: str) -> None:
    assert style.sci(x) == text


def test_labels_name_the_simulated_values() -> None:
    cfg = Config().replace(v_c=2.5e-6, mu=0.0)
    assert style.system_label(cfg) == (
        r"$\mu = 0$, $r_p = 0.2$, $v_c = 2.5\times10^{-6}\,d/\tau_c$"
    )
    qs = Config().replace(protocol="quasistatic")
    assert style.legend_labels([Config(), qs])[1] == "quasi-static"
    assert style.varying_keys([Config(), cfg]) == ["mu", "v_c"]


def test_texts_outside_finds_a_cut_caption_and_passes_a_placed_one() -> None:
    with matplotlib.pyplot.style.context(style.STYLE):
        fig, ax = matplotlib.pyplot.subplots(figsize=(4, 3))
        fig.text(0.5, 0.01, "a caption far too long for this narrow figure " * 2)
        assert len(style.texts_outside(fig)) == 1
        matplotlib.pyplot.close(fig)
        fig, ax = matplotlib.pyplot.subplots(figsize=(4, 3))
        style.add_caption(fig, [f"part {k} of a long caption" for k in range(8)])
        ax.set_xlim(0, 1)  # ticks outside the view exist but are not drawn: not counted
        ax.set_xticks([-1.0, 0.0, 1.0, 2.0])
        assert style.texts_outside(fig) == []
        matplotlib.pyplot.close(fig)


def _snapshot() -> dict[str, np.ndarray]:
    """Three disks of diameter 1 in a row on y = 1, touching; the first also touches the
    left wall (normal from the wall to the disk: +x); a fourth disk, alone."""
    return {
        "positions": np.array([[1.0, 1.0], [2.0, 1.0], [3.0, 1.0], [6.0, 6.0]]),
        "diameters": np.ones(4),
        "contacts/i": np.array([0, 0, 1]),
        "contacts/j": np.array([-1, 1, 2]),
        "contacts/fn": np.array([2.0, -1.0, 3.0]),
        "contacts/nx": np.array([1.0, -1.0, -1.0]),
        "contacts/ny": np.zeros(3),
    }


def test_wall_contacts_end_at_the_contact_point() -> None:
    net = network_segments(_snapshot())
    np.testing.assert_array_equal(net["wall"], [True, False, False])
    np.testing.assert_allclose(net["segments"][0], [[1.0, 1.0], [0.5, 1.0]])  # d/2 from i
    np.testing.assert_allclose(net["segments"][1], [[1.0, 1.0], [2.0, 1.0]])  # centre to centre
    np.testing.assert_allclose(net["force"], [2.0, 1.0, 3.0])  # |F_n|


def test_rattlers_have_fewer_than_two_contacts() -> None:
    # disk 0: wall + disk 1; disk 1: two disks; disk 2: one; disk 3: none
    np.testing.assert_array_equal(rattlers(_snapshot()), [False, False, True, True])


def test_anisotropy_undefined_and_transient_regions() -> None:
    rho = np.linspace(0.6, 0.9, 7)
    tau = np.array([np.nan, np.nan, 0.9, 0.4, 0.2, 0.1, 0.1])
    where = undefined_anisotropy(rho, tau, 0.78)
    np.testing.assert_array_equal(where["undefined"], [1, 1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(where["transient"], [0, 0, 1, 1, 0, 0, 0])


def test_mobilised_friction_of_each_contact() -> None:
    """|F_t| / (mu |F_n|): half the cap, the cap (sliding), no normal force, and the cap
    with the tangential force of either sign."""
    from forcechain.plot.figures import SLIDING, mobilization

    snap = {
        "contacts/fn": np.array([2.0, 2.0, 0.0, 1.0]),
        "contacts/ft": np.array([0.5, -1.0, 0.3, 0.5]),
    }
    m = mobilization(snap, 0.5)
    np.testing.assert_allclose(m, [0.5, 1.0, 0.0, 1.0])
    assert list(m >= SLIDING) == [False, True, False, True]
