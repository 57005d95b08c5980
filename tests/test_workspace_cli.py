"""``emdopt workspace`` through main(argv)."""

from __future__ import annotations

import json

import matplotlib.image as mpimg
import numpy as np
import pytest

from emdopt.cli import main


def test_workspace_json(capsys):
    code = main(["workspace", "--vehicle", "ch47", "--washout", "emd-ch47", "--platform", "srs",
                 "--task", "mode-excitation", "--json"])
    out, _ = capsys.readouterr()
    assert code == 0
    doc = json.loads(out)
    keys = {"platform", "task", "washout", "feasible", "max_stroke_fraction", "min_margin_m", "first_violation_s",
            "excursions", "tilt_rate_limited"}
    assert keys <= set(doc)
    assert doc["feasible"] is True and doc["first_violation_s"] is None
    assert set(doc["excursions"]) == {"x_m", "z_m", "theta_deg"}
    assert 0 < doc["max_stroke_fraction"] < 1 and 0 < doc["min_margin_m"] < 0.56


def test_workspace_violation_and_plot(capsys, tmp_path):
    png = tmp_path / "ws.png"
    code = main(["workspace", "--washout", "desdemona", "--platform", "moog-6dof2000e", "--task", "mode-excitation",
                 "--plot", str(png), "--json"])
    doc = json.loads(capsys.readouterr()[0])
    assert code == 0 and doc["feasible"] is False and doc["first_violation_s"] > 0
    assert doc["max_stroke_fraction"] > 1 and doc["min_margin_m"] < 0
    img = mpimg.imread(png)
    assert img.shape[0] > 300 and np.std(img[..., :3]) > 0.01


def test_workspace_table(capsys):
    assert main(["workspace", "--washout", "emd-ah64", "--task", "cyclic-doublet"]) == 0
    out = capsys.readouterr()[0]
    assert "peak stroke used" in out and " m" in out and "deg" in out


@pytest.mark.parametrize("argv,message", [
    (["--platform", "nope"], "unknown platform 'nope' (valid: desdemona, moog-6dof2000e, srs"),
    (["--task", "nope"], "unknown task 'nope' (valid: accel-decel"),
], ids=["platform", "task"])
def test_workspace_bad_names(capsys, argv, message):
    code = main(["workspace", "--washout", "emd-ch47", *argv])
    err = capsys.readouterr()[1]
    assert code == 2 and message in err and err.count("\n") == 1
