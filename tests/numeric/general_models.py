"""Models beyond the paper's shared by the numeric tests (the issue's example file, a
three-harmonic asymmetric contact-damped gear model, a two-element element-form model)."""

from __future__ import annotations

def general_model():
    """The issue's example model file gearsym/examples/gear_general.toml."""
    import tomllib
    from pathlib import Path

    import gearsym
    from gearsym.model.toml import model_from_table

    with (Path(gearsym.__file__).parent / "examples" / "gear_general.toml").open("rb") as fh:
        return model_from_table(tomllib.load(fh)["model"])


def three_harmonic_model(f_av: float = 0.1):
    """Three stiffness and three transmission-error harmonics, back gap 0.6, contact damping."""
    from gearsym.model import gear_model

    return gear_model(xi=0.024, omega=0.61, f_av=f_av, k=[0.06, 0.03, 0.015], k_phase=[0.0, 0.7, -0.4],
                      f_e=[0.25, 0.04, 0.02], phi=[0.0, 1.3, 2.1], backlash_back=0.6, damping="contact")


#: ``two_element_model`` as a model file (what a user writes; the CLI tests use it with --config).
TWO_ELEMENT_TOML = """\
[model]
name = "two_stops"
coordinates = ["u"]
mass = [[2]]
linear_damping = [[0.00390625]]
linear_stiffness = [[0.015625]]
load = [0.125]
omega = 0.7
parameters = {c = 0.05, a1 = 0.2, psi2 = 0.5, p1 = 0.3}

[[model.element]]
name = "mesh"
direction = [1]
gap = [1.0, 0.625]
stiffness = [1.0, 0.0625, 0.03125]
stiffness_phase = [0, "psi2"]
damping = "c"
damping_when = "contact"

[[model.element]]
name = "stop"
direction = [-1.0]
gap = [1.5, 2.0]
stiffness = [0.5]
damping = 0.0078125

[[model.forcing]]
order = 1
amplitude = "a1"
phase = "p1"

[[model.forcing]]
order = 3
amplitude = 0.015625
omega_power = 2
"""


def two_element_model():
    """Element form: mass 2, linear C and K, a contact-damped mesh gap [-0.625, 1] with two
    stiffness harmonics, and a reversed (direction -1) stop engaging at u > 2 and u < -1.5
    (the model file :data:`TWO_ELEMENT_TOML`).

    The numbers are dyadic (exact in binary) and the phases are parameters, so that SymPy's
    folding of Float constants in the generated field is exact and both fields agree to 1e-35.
    """
    import tomllib

    from gearsym.model.toml import model_from_table

    return model_from_table(tomllib.loads(TWO_ELEMENT_TOML)["model"])
