"""Bad input is refused with a ValueError naming the parameter and its allowed range."""

import numpy as np
import pytest

from confgas.md import EDMD, ImposedMode, random_state
from confgas.md.scene import md_section

POS, VEL, BOX = random_state(20, 0.1, 1.0, seed=0)


@pytest.mark.parametrize(
    "change, match",
    [
        ({"positions": np.vstack([POS[:-1], POS[:1] + [0.5, 0.0]])}, r"disks 0 and 19 overlap"),
        ({"positions": POS + [BOX, 0.0]}, r"positions = .* outside the allowed range \[0, "),
        ({"positions": np.where(POS == POS[3, 0], -0.1, POS)}, r"positions = \S+ is outside"),
        ({"positions": POS[:, :1]}, r"positions must have shape \(N, 2\)"),
        ({"velocities": VEL[:-1]}, r"velocities must have shape"),
        ({"velocities": np.where(VEL == VEL[0, 0], np.nan, VEL)}, r"velocities of disk 0 = \[ *nan .* are not finite"),
        ({"alpha": 0.0}, r"alpha = \S+ is outside the allowed range \(0, 1\]"),
        ({"alpha": 1.2}, r"alpha = \S+ is outside the allowed range \(0, 1\]"),
        ({"delta": -1e-3}, r"delta = \S+ is outside the allowed range \[0, inf\)"),
        ({"box": 3.0, "positions": POS[:2] * 0.1, "velocities": VEL[:2]}, r"box = \S+ is outside .* \[4, inf\)"),
        ({"positions": POS[:1], "velocities": VEL[:1]}, r"N \(number of disks\) = 1 must be an integer >= 2"),
        ({"cell_size": 0.5}, r"cell_size = \S+ is outside the allowed range \[1, "),
    ],
)
def test_constructor_refuses(change, match):
    args = {"positions": POS, "velocities": VEL, "box": BOX, "alpha": 0.7, "delta": 0.01, **change}
    with pytest.raises(ValueError, match=match):
        EDMD(**args)


@pytest.mark.parametrize(
    "args, match",
    [
        ((1, 0.05), r"N = 1 must be an integer >= 2"),
        ((100, 0.8), r"density = \S+ is outside the allowed range \(0, 0.5\]"),
        ((100, 0.0), r"density = \S+ is outside"),
        ((100, 0.05, -1.0), r"T0 = \S+ is outside"),
    ],
)
def test_random_state_refuses(args, match):
    with pytest.raises(ValueError, match=match):
        random_state(*args, seed=0) if len(args) == 3 else random_state(*args, 1.0, seed=0)


def test_run_refuses_negative_collisions():
    with pytest.raises(ValueError, match="collisions = -1 must be an integer >= 0"):
        EDMD(POS, VEL, BOX).run(-1)


@pytest.mark.parametrize(
    "mode, match",
    [
        ({"field": "pressure", "amplitude": 0.1}, "mode field = 'pressure' must be one of"),
        ({"field": "rho", "amplitude": 1.5}, r"mode amplitude = \S+ is outside the allowed range \(-1, 1\)"),
        ({"field": "w_perp", "amplitude": 0.1, "direction": "z"}, "mode direction = 'z'"),
        ({"field": "theta", "amplitude": 0.1, "harmonic": 0}, "mode harmonic = 0 must be an integer >= 1"),
    ],
)
def test_mode_refuses(mode, match):
    with pytest.raises(ValueError, match=match):
        ImposedMode(**mode)


@pytest.mark.parametrize(
    "md, match",
    [
        ({"N": 10, "density": 0.05, "alpha": 1, "tau_max": 1, "temperature": 2}, r"unknown md keys \['temperature'\]"),
        ({"N": 10, "density": 0.05, "alpha": 1, "tau_max": -1}, r"tau_max = \S+ is outside"),
        ({"N": 10, "density": 0.05, "alpha": 1, "tau_max": 1, "delta": 1, "delta_star0": 1},
         "either delta or delta_star0"),
        ({"N": 10, "density": 0.05, "alpha": 1, "tau_max": 1, "plots": ["fig9"]}, r"unknown plots \['fig9'\]"),
        ({"N": 10, "density": 0.05, "alpha": 1, "tau_max": 1, "plots": ["fig7"]}, "fig7 needs snapshots"),
    ],
)
def test_scene_refuses(md, match):
    with pytest.raises(ValueError, match=match):
        md_section({"md": md})
