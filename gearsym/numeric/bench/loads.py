"""The bench's models and loads: the general model (a shipped example file) and the loads whose
attractors the rows use (periodic for accuracy, chaotic, no impact), and the kernel's cost target.
"""

from __future__ import annotations

from pathlib import Path


#: Loads whose attractor from (0, 0) is period-1 (checked at run time: the period is reported).
PERIODIC_LOADS = (0.08, 0.09, 0.1)


CHAOTIC_LOAD = 0.05


#: The general model of the bench: 3 harmonics, asymmetric backlash, contact damping.
GENERAL_MODEL_FILE = "gear_3harmonic.toml"


def general_model():
    """The bench's general model, read from the shipped example file (through the model store,
    as the CLI's ``--config`` is: a fresh process restores it with no SymPy)."""
    import tomllib
    from pathlib import Path

    from ...store import model_from_table

    path = Path(__file__).resolve().parents[2] / "examples" / GENERAL_MODEL_FILE
    return model_from_table(tomllib.loads(path.read_text())["model"], where=GENERAL_MODEL_FILE)


#: A load whose motion never leaves the contact region D1 (u > 1, no crossing at all).
NO_IMPACT_LOAD = 0.3


#: A load of the bearing-clearance example whose period-1 orbit crosses no boundary (the mesh and
#: both bearings stay in drive-side contact): its run fixes the n-D kernel's sub-step cost.
BEARING_NO_IMPACT_LOAD = 1.0


#: Target kernel cost per trajectory-period of the paper model.
KERNEL_TARGET_PER_PERIOD = 1.0e-6

