"""Issue 21, the bindings as strict as the command line: a dict that contains itself, or is
nested past the TOML parser's recursion limit, once overflowed the interpreter's stack (a
segfault); counts and shards out of range raised OverflowError naming nothing; and a
seeded fuzz over ``from_dict``/``with_`` never crashes the interpreter."""

import copy
import math
import random

import pytest

import diveplane
from diveplane import DiveplaneError


@pytest.fixture
def fig3(repo):
    return diveplane.load_scenario(repo / "scenarios/paper/fig3_nominal.toml")


def nested(depth, leaf=1.0):
    d = leaf
    for _ in range(depth):
        d = {"a": d}
    return d


def test_a_dict_that_contains_itself_is_refused_not_a_stack_overflow(repo):
    d = {}
    d["a"] = d
    with pytest.raises(DiveplaneError, match=r"field `a\.a`: the value contains itself"):
        diveplane.Scenario.from_dict(d, base_dir=repo)
    lst = []
    lst.append(lst)
    with pytest.raises(DiveplaneError, match=r"contains itself"):
        diveplane.Scenario.from_dict({"x": lst}, base_dir=repo)


def test_a_dict_nested_past_the_parsers_limit_is_refused_not_a_stack_overflow(repo, fig3):
    with pytest.raises(DiveplaneError, match=r"nested deeper than 80 levels"):
        diveplane.Scenario.from_dict(nested(20_000), base_dir=repo)
    d = {}
    d["a"] = d
    with pytest.raises(DiveplaneError, match=r"plant\.scale"):
        fig3.with_({"plant.scale": d})
    with pytest.raises(DiveplaneError, match=r"plant\.scale"):
        fig3.with_({"plant.scale": nested(20_000)})
    # A shared (not cyclic) value is a tree after all.
    shared = {"k": 1.0}
    with pytest.raises(DiveplaneError) as e:
        diveplane.Scenario.from_dict({"x": shared, "y": shared}, base_dir=repo)
    assert "contains itself" not in str(e.value)


def test_a_negative_thread_count_or_shard_is_a_value_error_naming_it(repo):
    spec = repo / "sweeps/bench_1000.toml"
    for threads in (-1, 0, 1025, 1.5, "2", True):
        with pytest.raises(DiveplaneError, match=r"threads"):
            diveplane.sweep(spec, threads=threads)
    for shard in ((-1, 2), (2, 2), (0, 0), (0, -1), "-1/2"):
        with pytest.raises(DiveplaneError, match=r"shard"):
            diveplane.sweep(spec, shard=shard)
    assert issubclass(DiveplaneError, ValueError)


def test_resume_without_out_is_refused(repo):
    with pytest.raises(DiveplaneError, match=r"resume=True needs out"):
        diveplane.sweep(repo / "sweeps/bench_1000.toml", resume=True)


def test_merge_shards_of_non_tables_names_the_argument():
    for bad in ([1, 2], [None], 5):
        with pytest.raises(DiveplaneError, match=r"tables"):
            diveplane.merge_shards(bad)


def _mutate(rng, value, depth=0):
    """A random edit of a scenario value: extreme numbers, wrong types, nesting, cycles."""
    choices = [
        math.nan, math.inf, -math.inf, -1e300, 1e300, 0.0, -1, 2**63, "x", "", True, [], {}, [1.0, "a"],
        None, nested(rng.randrange(1, 200)),
    ]
    if isinstance(value, dict) and value and depth < 3 and rng.random() < 0.7:
        value = dict(value)
        key = rng.choice(sorted(value))
        value[key] = _mutate(rng, value[key], depth + 1)
        if rng.random() < 0.1:
            value["extra"] = 1.0
        if rng.random() < 0.05:
            value["self"] = value
        return value
    return rng.choice(choices)


def test_seeded_fuzz_over_from_dict_and_with_never_crashes(repo, fig3):
    rng = random.Random(21)
    base = fig3.to_dict()
    keys = [
        "controller.k1", "command.lambda_c", "command.governor", "simulation.sample_s", "plant.scale",
        "foils.st_max", "sea", "actuators.camber_max_m", "controller.bandwidth_rad_s", "initial.z_m",
    ]
    for _ in range(60):
        d = _mutate(rng, copy.deepcopy(base))
        try:
            diveplane.Scenario.from_dict(d, base_dir=repo / "scenarios/paper")
        except DiveplaneError as e:
            assert "\n" not in str(e), str(e)
        key = rng.choice(keys)
        try:
            fig3.with_({key: _mutate(rng, {"v": 1.0})})
        except DiveplaneError as e:
            assert "\n" not in str(e), str(e)


def test_a_bad_value_in_a_sweep_dict_names_its_field_not_a_line_of_a_hidden_file(repo):
    try:
        import tomllib
    except ImportError:  # Python < 3.11
        import tomli as tomllib

    d = tomllib.loads((repo / "sweeps/bench_1000.toml").read_text())
    d["samples"] = math.nan
    with pytest.raises(DiveplaneError, match=r"<dict>: field `samples`: ") as e:
        diveplane.sweep(d, base_dir=repo / "sweeps")
    assert ":5:" not in str(e.value)
    d = tomllib.loads((repo / "sweeps/bench_1000.toml").read_text())
    d["parameter"][1]["low"] = "x"
    with pytest.raises(DiveplaneError, match=r"field `parameter\[1\]\.low`"):
        diveplane.sweep(d, base_dir=repo / "sweeps")
