"""The bad-model table: every wrong model file is one line on stderr, exit 2, nothing written."""

import pytest

from gearsym.cli import main

GOOD_ELEMENT = """
[model]
coordinates = ["u"]
omega = 0.61
mass = [[1.0]]
load = [0.1]
[[model.element]]
name = "mesh"
direction = [1.0]
gap = [1.0, 0.6]
stiffness = [1.0, 0.06]
damping = 0.048
{extra_element}
[[model.forcing]]
order = {order}
amplitude = [0.093]
{extra_forcing}
"""

# (model file text, a fragment the one-line message must contain)
CASES = [
    ("[model]\nk = [0.1, 1.1]\n", "k(t) reaches"),     # k(t) = 1 - 1.1 < 0 at omega t = pi/2
    ("[model]\nk = [0.99, 0.2]\nk_phase = [0.0, 3.14159]\n", "k(t) reaches"),
    ("[model]\nk1 = 1.2\nk = [0.1]\n", "not both"),
    # a bad value is named as the user wrote it: the key and its value (issue 23 item 6)
    ("[model]\nbacklash_back = -0.4\nf_av = 0.1\n", "backlash_back = -0.4: must be >= 0"),
    ("[model]\nk = [0.1, 1.1]\n", "with k1 = 0.1, k2 = 1.1"),
    ("[model]\nk = [0.06]\nbacklash_back = \"-0.4\"\n", "backlash_back = '-0.4' is not a number"),
    ("[model]\n[model.stiffness]\nform = \"rectangular\"\ncontact_ratio = 1.6\nstiffness_ratio = -1.5\nharmonics = 4\n",
     "stiffness_ratio = -1.5 must be a positive number"),
    ("[model]\nbacklash_bakc = 0.5\nf_av = 0.1\n", "did you mean 'backlash_back'"),
    ("[model]\nf_avg = 0.1\nk = [0.1]\n", "did you mean 'f_av'"),
    ("[model]\nf_e = [0.25, 0.04]\nphi = [0.0]\n", "phi has 1 values but f_e has 2"),
    ("[model]\nk = [0.06, 0.03]\nk_phase = [0.1]\n", "k_phase has 1 values but k has 2"),
    ("[model]\nk = []\n", "is empty"),
    ("[model]\nk = [0.06]\nomega = 0.0\n", "omega=0.0 must be > 0"),
    ("[model]\nk = [0.06]\nomega = -1.0\n", "omega=-1.0"),
    ("[model]\nk = [0.06]\nxi = -0.1\n", "xi=-0.1 must be >= 0"),
    ("[model]\nk = [0.06]\ndamping = \"sometimes\"\n", "allowed: 'always', 'contact'"),
    ("[model]\nk = [0.06]\nxi = \"0.02\"\n", "is not a number"),           # strings are never parsed
    ("[model]\nk = [0.06]\nf_av = \"__import__('os')\"\n", "is not a number"),
    ("[model]\nk = [0.06]\nxi = true\n", "is not a number"),
    ("[model]\nk = [0.06]\nf_av = nan\n", "not finite"),
    ("[model]\nk = [0.06, inf]\n", "not finite"),
    ("[model]\n[model.stiffness]\nform = \"rectangular\"\ncontact_ratio = 2.5\nstiffness_ratio = 1.5\nharmonics = 4\n",
     "contact_ratio = 2.5 must lie in (1, 2)"),
    ("[model]\n[model.stiffness]\nform = \"rectangular\"\ncontact_ratio = 1.6\nstiffness_ratio = 1.5\nharmonics = 0\n",
     "harmonics = 0"),
    ("[model]\n[model.stiffness]\nform = \"sawtooth\"\n", "allowed: 'rectangular'"),
    ("[model]\nk = [0.06]\n[model.stiffness]\nform = \"rectangular\"\n", "not both"),
    (GOOD_ELEMENT.format(extra_element="", order="1.5", extra_forcing=""), "whole multiple"),
    (GOOD_ELEMENT.format(extra_element="", order="0", extra_forcing=""), "whole multiple"),
    (GOOD_ELEMENT.format(extra_element="stifness = 2.0", order="1", extra_forcing=""),
     "did you mean 'stiffness'"),
    (GOOD_ELEMENT.format(extra_element="", order="1", extra_forcing="phase = \"p9\""),
     "names no declared parameter"),
    (GOOD_ELEMENT.format(extra_element="damping_when = \"never\"", order="1", extra_forcing=""),
     "damping_when = 'never'"),
    (GOOD_ELEMENT.replace("mass = [[1.0]]", "mass = [[0.0]]").format(
        extra_element="", order="1", extra_forcing=""), "singular"),
    (GOOD_ELEMENT.replace("mass = [[1.0]]", "mass = [[1.0, 0.0]]").format(
        extra_element="", order="1", extra_forcing=""), "1 x 1"),
    (GOOD_ELEMENT.replace('direction = [1.0]', 'direction = [1.0, 2.0]').format(
        extra_element="", order="1", extra_forcing=""), "direction has 2 values"),
    (GOOD_ELEMENT.replace('gap = [1.0, 0.6]', 'gap = [1.0, -0.6]').format(
        extra_element="", order="1", extra_forcing=""), "gap = [1.0, -0.6]: the back side -0.6 must be >= 0"),
    (GOOD_ELEMENT.replace('gap = [1.0, 0.6]', 'gap = ["b", 0.6]').replace(
        "omega = 0.61", "omega = 0.61\nparameters = {{ b = -0.3 }}").format(
        extra_element="", order="1", extra_forcing=""), "b = -0.3: must be >= 0 (the drive-side gap of element 'mesh')"),
    (GOOD_ELEMENT.replace('damping = 0.048', 'damping = -0.048').format(
        extra_element="", order="1", extra_forcing=""), "element 'mesh': the damping -0.048 must be >= 0"),
    (GOOD_ELEMENT.replace('stiffness = [1.0, 0.06]', 'stiffness = [0.05, 0.06]').format(
        extra_element="", order="1", extra_forcing=""), "k(t) reaches"),
    (GOOD_ELEMENT.replace('coordinates = ["u"]', 'coordinates = ["u", "u"]').format(
        extra_element="", order="1", extra_forcing=""), "repeat a name"),
    (GOOD_ELEMENT.replace('omega = 0.61\n', '').format(
        extra_element="", order="1", extra_forcing=""), "omega is missing"),
    ("model = 3\n", "must be a table"),
    # the train forms (gearsym.model.trains): named values only
    ("[model]\nform = \"bearing_clearence\"\n", "did you mean 'bearing_clearance'"),
    ("[model]\nform = \"bearing_clearance\"\nkapa_p = 3.0\n", "did you mean 'kappa_p'"),
    ("[model]\nform = \"bearing_clearance\"\nmu_p = -0.5\n", "mu_p = -0.5 must be > 0"),
    ("[model]\nform = \"bearing_clearance\"\nbeta_g = -0.1\n", "beta_g = -0.1 must be >= 0"),
    ("[model]\nform = \"bearing_clearance\"\nkappa_p = \"1/mu_p\"\n", "is not a number"),
    ("[model]\nform = \"bearing_clearance\"\nk1 = 1.5\n", "k(t) reaches"),
    ("[model]\nform = \"idler\"\nmu_i = 1.2\n", "mu_i = 1.2 must lie in (0, 1)"),
    ("[model]\nform = \"idler\"\nphi2 = 0.3\n", "did you mean 'phi_2'"),
]


@pytest.mark.parametrize("text, fragment", CASES, ids=[f"case{i:02d}" for i in range(len(CASES))])
def test_bad_model_file(text, fragment, tmp_path, capsys):
    cfg = tmp_path / "model.toml"
    cfg.write_text(text)
    plot = tmp_path / "out.png"
    try:
        code = main(["simulate", "--config", str(cfg), "--periods", "2", "--transient", "0",
                     "--plot", str(plot)])
    except SystemExit as exc:
        code = exc.code
    cap = capsys.readouterr()
    assert code == 2
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1, cap.err
    assert "Traceback" not in cap.err
    assert fragment in lines[0], lines[0]
    assert cap.out == ""
    assert sorted(p.name for p in tmp_path.iterdir()) == ["model.toml"]


def test_table_has_at_least_twenty_cases():
    assert len(CASES) >= 20


def test_good_element_file_is_accepted(tmp_path, capsys):
    """The template of the table itself is a valid model (so every case fails for its own reason)."""
    cfg = tmp_path / "model.toml"
    cfg.write_text(GOOD_ELEMENT.format(extra_element="", order="1", extra_forcing=""))
    code = main(["simulate", "--config", str(cfg), "--periods", "2", "--transient", "0", "--json"])
    assert code == 0
    assert '"status": "ok"' in capsys.readouterr().out
