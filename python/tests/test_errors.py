"""Bad input raises DiveplaneError (a ValueError) naming the file (or the dict) and the
field, as the command line does, and never crashes the interpreter."""

import copy
import math

import pytest

import diveplane
from diveplane import DiveplaneError


@pytest.fixture
def fig3(repo):
    return diveplane.load_scenario(repo / "scenarios/paper/fig3_nominal.toml")


def from_dict(repo, d):
    return diveplane.Scenario.from_dict(d, base_dir=repo / "scenarios/paper")


def changed(d, table, key, value=None, remove=False):
    d = copy.deepcopy(d)
    target = d if table is None else d[table]
    if remove:
        del target[key]
    else:
        target[key] = value
    return d


def test_error_is_a_value_error():
    assert issubclass(DiveplaneError, ValueError)


def test_missing_field(repo, fig3):
    with pytest.raises(DiveplaneError, match=r"<dict>: field `controller`: missing field `k1`"):
        from_dict(repo, changed(fig3.to_dict(), "controller", "k1", remove=True))
    with pytest.raises(DiveplaneError, match=r"field `\(top level\)`: missing field `command`"):
        from_dict(repo, changed(fig3.to_dict(), None, "command", remove=True))


def test_unknown_field(repo, fig3):
    with pytest.raises(DiveplaneError, match=r"field `simulation`: unknown field `step`, expected one of .*`step_s`"):
        from_dict(repo, changed(fig3.to_dict(), "simulation", "step", 1e-3))
    with pytest.raises(DiveplaneError, match=r"fig3_nominal.toml: field `controller`: unknown field `kk`"):
        fig3.with_({"controller.kk": 1.0})


def test_nan_and_out_of_range_values(repo, fig3):
    with pytest.raises(DiveplaneError, match=r"field `controller.k1`: .*NaN"):
        from_dict(repo, changed(fig3.to_dict(), "controller", "k1", math.nan))
    with pytest.raises(DiveplaneError, match=r"fig3_nominal.toml: field `command.lambda_c`: -1 1/s is outside the plausible range \(0, 10\]"):
        fig3.with_({"command.lambda_c": -1.0})
    with pytest.raises(DiveplaneError, match=r"field `controller.lambda_0/lambda_1/lambda_2`: .*not Hurwitz"):
        fig3.with_(controller__lambda_2=-17.0)


def test_nan_in_a_file_names_file_and_field(repo, tmp_path):
    text = (repo / "scenarios/paper/fig3_nominal.toml").read_text().replace("k1 = 1.0", "k1 = nan")
    path = tmp_path / "bad.toml"
    path.write_text(text.replace("../../vehicles/paper.toml", str(repo / "vehicles/paper.toml")))
    with pytest.raises(DiveplaneError, match=r"bad.toml: field `controller.k1`: .*NaN"):
        diveplane.load_scenario(path)


def test_wrong_types(repo, fig3):
    with pytest.raises(DiveplaneError, match=r"field `controller`: invalid type: string \"x\", expected f64"):
        fig3.with_({"controller.k1": "x"})
    with pytest.raises(DiveplaneError, match=r"field `controller.k1`: None .* is not a TOML value"):
        from_dict(repo, changed(fig3.to_dict(), "controller", "k1", None))
    with pytest.raises(DiveplaneError, match=r"expected a dict"):
        diveplane.Scenario.from_dict([1, 2])


def test_bad_paths(repo, fig3, tmp_path):
    with pytest.raises(DiveplaneError, match=r"nope.toml: cannot read file"):
        diveplane.load_scenario(tmp_path / "nope.toml")
    with pytest.raises(DiveplaneError, match=r"<dict>: field `vehicle` names .*missing.toml, which cannot be read"):
        from_dict(repo, changed(fig3.to_dict(), None, "vehicle", "missing.toml"))
    with pytest.raises(DiveplaneError, match=r"nope.toml: cannot read file"):
        diveplane.analyze(tmp_path / "nope.toml")
    with pytest.raises(DiveplaneError, match=r"field `vehicle.x`: .*is not a table"):
        fig3.with_({"vehicle.x": 1})


def test_malformed_toml_text():
    with pytest.raises(DiveplaneError, match=r"scenario TOML text"):
        diveplane.Scenario.from_toml("name = ")


def test_bad_vehicle_dict(repo):
    with pytest.raises(DiveplaneError, match=r"<dict>: field `reference`: missing field `length`"):
        diveplane.analyze({"reference": {}}, base_dir=repo)
