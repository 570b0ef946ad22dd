"""The helpers that draw the papers on the study figures, and the wheel-aware fade of seed 003's
profiles, against hand values."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from ridelab.errors import ParameterError  # noqa: E402
from ridelab.plot import studies as P  # noqa: E402


def test_paper_artists_are_read_back_with_their_values():
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2)
    a.plot([0, 1], [0, 1], label="ridelab")
    P.paper_points(a, [0.2, 0.5], [0.05, -0.024], label="Fig 5 extremes")
    P.paper_levels(a, [1.04, 10.45], label="paper Table 1", axis="x")
    P.paper_band(b, 10.0, 14.0, label="chaos band")
    P.paper_levels(b, [0.2], label="critical amplitude")
    got = P.paper_values(fig)
    assert set(got) == {"paper: Fig 5 extremes", "paper Table 1", "paper: chaos band",
                        "paper: critical amplitude"}
    assert np.allclose(sorted(got["paper: Fig 5 extremes"]), [-0.024, 0.05])
    assert np.allclose(sorted(got["paper Table 1"]), [1.04, 10.45])
    assert np.allclose(got["paper: chaos band"], [10.0, 14.0])
    assert np.allclose(got["paper: critical amplitude"], [0.2])
    # one legend entry per paper series, the ridelab curve beside it
    labels = a.get_legend_handles_labels()[1]
    assert labels == ["ridelab", "paper: Fig 5 extremes", "paper Table 1"]
    with pytest.raises(ParameterError, match="axis"):
        P.paper_levels(a, [1.0], label="x", axis="z")
    plt.close(fig)


def test_paper_bars_are_read_back():
    import matplotlib.pyplot as plt

    fig = P.figure_bars(["a", "b"], {"paper": [2.0, -2.2], "ridelab": [3.0, -11.5]},
                        ylabel="deviation [%]", title="t")
    assert np.allclose(sorted(P.paper_values(fig)["paper"]), [-2.2, 2.0])
    plt.close(fig)


def test_every_period_has_its_own_colour():
    c = P.period_colors(40)
    periods = [c[f"period-{k}"] for k in range(1, 41)]
    assert len(set(periods)) == 40
    assert c["period-4"] != c["period-14"]
    assert not set(periods) & {c["quasi-periodic"], c["chaotic"], c["diverged"]}


def test_relabel_puts_words_for_parameter_paths():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    ax.set_xlabel("excitation.frequency_hz [Hz]")
    ax.set_ylabel("body.z_dot [m/s]")
    P.relabel(fig, {"excitation.frequency_hz": "excitation frequency f", "body.z": "x2",
                    "body.z_dot": "body velocity"})
    assert ax.get_xlabel() == "excitation frequency f [Hz]"
    assert ax.get_ylabel() == "body velocity [m/s]"  # the longer path first
    plt.close(fig)


def test_faded_under_wheels_is_zero_over_the_wheelbase_then_a_half_cosine():
    from ridelab.road import Profile
    from ridelab.studies.common import faded_under_wheels

    x = np.linspace(0.0, 10.0, 1001)
    p = faded_under_wheels(Profile(x, np.ones_like(x)), 2.814, 1.1256)
    assert np.all(p.z[x <= 2.814] == 0.0)
    inside = (x > 2.814) & (x < 2.814 + 1.1256)
    assert np.allclose(p.z[inside], 0.5 * (1 - np.cos(np.pi * (x[inside] - 2.814) / 1.1256)))
    assert np.all(p.z[x >= 2.814 + 1.1256] == 1.0)
    with pytest.raises(ParameterError, match="wheelbase"):
        faded_under_wheels(Profile(x, np.ones_like(x)), -1.0, 1.0)
    with pytest.raises(ParameterError, match="fade"):
        faded_under_wheels(Profile(x, np.ones_like(x)), 1.0, 0.0)
