"""The paper's gradient critic law (ltlplan.control.critic.gradient_rate) as a part: by hand, and
the normalised step's bound; no ODE."""

import numpy as np
import pytest

from ltlplan.control.critic import gradient_rate


def test_gradient_rate_by_hand():
    om = np.array([3.0, -4.0])          # |omega|^2 = 25
    assert np.allclose(gradient_rate(10.0, 2.0, om), -10.0 * 2.0 / 26.0 ** 2 * om, rtol=1e-15)
    assert np.all(gradient_rate(10.0, 0.0, om) == 0.0)
    assert np.allclose(gradient_rate(1.0, -1.0, om), om / 676.0)     # a negative residual raises V


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
def test_normalised_step_is_bounded(scale):
    # |theta'| = alpha |e_c| |omega| / (1 + |omega|^2)^2 <= alpha |e_c| * 3 sqrt(3) / 16 (its max over |omega|)
    om = scale * np.array([1.0, 2.0, 2.0])
    rate = gradient_rate(1.0, 1.0, om)
    assert np.linalg.norm(rate) <= 3 * np.sqrt(3) / 16 + 1e-15
