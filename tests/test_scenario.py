"""Tests of monorail_sim.scenario: the scenario schema, its loader and its messages."""

from __future__ import annotations

import math
import pickle
import warnings
from pathlib import Path

import pytest

from monorail_sim import registry
from monorail_sim.scenario import (
    SHIPPED_VEHICLE,
    Scenario,
    ScenarioError,
    ScenarioWarning,
    load,
    loads,
    override,
    parse_path,
    schema_reference,
)

SCENARIOS = sorted((Path(__file__).resolve().parents[1] / "scenarios").glob("*.yaml"))
FILE = "scenarios/bad.yaml"

# Lines 1-7. At 10 m/s (36 km/h) the 25 m transition exceeds the eq. 2.15 minimum
# 36^3 / (14 * 150) = 22.2 m and the cant is the eq. 2.18 standard 36^2 / (1.27 * 150) = 6.80 %,
# so this route gives no rule warning.
BASE = """\
name: test
speed: 10.0
track:
  segments:
    - {type: straight, length: 50}
    - {type: transition, length: 25}
    - {type: circular, length: 100, radius: 150, cant: 0.068, hand: right}
"""


def _error(text: str, file: str = FILE) -> ScenarioError:
    with pytest.raises(ScenarioError) as caught:
        loads(text, file)
    return caught.value


def _expect(err: ScenarioError, line: int | None, path: str, message: str) -> None:
    assert (err.file, err.line, err.path, err.message) == (FILE, line, path, message)
    where = f"{FILE}:{line}" if line is not None else FILE
    assert str(err) == (f"{where} {path}: {message}" if path else f"{where}: {message}")


# --- bad input -------------------------------------------------------------------------------


def test_wrong_type_names_what_was_got():
    err = _error(BASE.replace("speed: 10.0", "speed: fast"))
    _expect(err, 2, "speed", "must be a number, got 'fast'")


def test_wrong_type_integer_field():
    err = _error(BASE + "seed: 1.5\n")
    _expect(err, 8, "seed", "must be an integer, got 1.5")


def test_missing_nested_field_points_at_its_mapping():
    err = _error(BASE.replace(", hand: right", ""))
    _expect(err, 7, "track.segments[2].hand", "missing required field")


def test_missing_top_level_field_points_at_the_top_mapping():
    err = _error("# a comment\nspeed: 10.0\ntrack: {segments: [{type: straight, length: 5}]}\n")
    _expect(err, 2, "name", "missing required field")


def test_unknown_top_level_key():
    err = _error(BASE + "colour: red\n")
    assert err.line == 8 and err.path == "colour"
    assert err.message.startswith("unknown field 'colour'; expected one of: name, description,")
    # the full model's fields: those every model has, then its own
    assert err.message.endswith("outputs, metrics, track, roughness, wind, preload, tires, settle")


def test_unknown_nested_key_comes_before_the_missing_field_it_hides():
    err = _error(BASE.replace("radius: 150", "radus: 150"))
    _expect(err, 7, "track.segments[2].radus",
            "unknown field 'radus'; expected one of: length, radius, cant, hand, type")
    assert [p.path for p in err.problems] == ["track.segments[2].radus", "track.segments[2].radius"]


def test_unknown_key_line_is_the_key_line():
    text = BASE + "sensors:\n  rate: 1000\n  nois: none\n"
    err = _error(text)
    _expect(err, 10, "sensors.nois", "unknown field 'nois'; expected one of: rate, noise")


def test_negative_radius():
    err = _error(BASE.replace("radius: 150", "radius: -200"))
    _expect(err, 7, "track.segments[2].radius", "must be > 0 m, got -200")


def test_zero_radius():
    err = _error(BASE.replace("radius: 150", "radius: 0"))
    _expect(err, 7, "track.segments[2].radius", "must be > 0 m, got 0")


def test_transition_length_zero():
    err = _error(BASE.replace("transition, length: 25", "transition, length: 0"))
    _expect(err, 6, "track.segments[1].length", "must be > 0 m, got 0")


def test_cant_above_12_percent():
    err = _error(BASE.replace("cant: 0.068", "cant: 0.15"))
    _expect(err, 7, "track.segments[2].cant",
            "must be <= 0.12 (12 %, the thesis eq. 2.18 upper limit), got 0.15")


@pytest.mark.parametrize("speed", ["0", "-3.5"])
def test_speed_not_positive(speed):
    err = _error(BASE.replace("speed: 10.0", f"speed: {speed}"))
    _expect(err, 2, "speed", f"must be > 0 m/s, got {speed}")


def test_unknown_controller_lists_installed_ones():
    err = _error(BASE + "controller: {name: blfx}\n")
    installed = ", ".join(registry.names(registry.CONTROLLERS))
    assert {"constant", "passive", "uncontrolled"} <= set(installed.split(", "))
    _expect(err, 8, "controller.name", f"unknown controller 'blfx'; installed: {installed}")


def test_unknown_tire_model_lists_installed_ones():
    err = _error(BASE + "tires:\n  running: fiala\n  guide: michelin\n")
    installed = ", ".join(registry.names(registry.TIRE_MODELS))
    assert {"fiala", "linear", "magic_formula"} <= set(installed.split(", "))
    _expect(err, 10, "tires.guide.model", f"unknown tire model 'michelin'; installed: {installed}")


def test_unknown_roughness_class():
    err = _error(BASE + "roughness:\n  running: {psd: iso8608, class: Z}\n")
    _expect(err, 9, "roughness.running.class", "must be one of: A, B, C, D, E, F, G, H; got 'Z'")


def test_nan_is_an_error():
    err = _error(BASE.replace("radius: 150", "radius: .nan"))
    _expect(err, 7, "track.segments[2].radius", "must be finite, got nan")


def test_inf_is_an_error():
    err = _error(BASE.replace("speed: 10.0", "speed: .inf"))
    _expect(err, 2, "speed", "must be finite, got inf")


def test_nan_inside_plugin_params_is_an_error():
    err = _error(BASE + "controller:\n  name: constant\n  params: {voltage: .nan}\n")
    _expect(err, 10, "controller.params.voltage", "must be finite, got nan")


def test_malformed_yaml():
    err = _error(BASE + "wind: {speed: 3\n")
    _expect(err, 9, "", "malformed YAML: expected ',' or '}', but got '<stream end>'"
                        " (while parsing a flow mapping started on line 8)")


def test_malformed_yaml_indentation():
    err = _error("name: t\nspeed: 10\n  track: x\n")
    _expect(err, 3, "", "malformed YAML: mapping values are not allowed here")


def test_empty_file(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_text("# only a comment\n")
    with pytest.raises(ScenarioError) as caught:
        load(path)
    err = caught.value
    assert (err.file, err.line, err.path) == (str(path), None, "")
    assert str(err) == f"{path}: file is empty; expected a mapping of scenario fields"


def test_top_level_not_a_mapping():
    err = _error("# list\n- name: t\n")
    _expect(err, 2, "", "top level must be a mapping of scenario fields, got a list")


def test_file_not_found(tmp_path):
    missing = str(tmp_path / "nowhere.yaml")
    with pytest.raises(ScenarioError) as caught:
        load(missing)
    assert (caught.value.file, caught.value.line, caught.value.message) == (
        missing, None, "file not found")
    assert str(caught.value) == f"{missing}: file not found"


@pytest.mark.parametrize("duration", ["0", "-5"])
def test_duration_not_positive(duration):
    err = _error(BASE + f"duration: {duration}\n")
    _expect(err, 8, "duration", f"must be > 0 s or 'to_end', got {duration}")


def test_duration_past_the_route_end():
    # 175 m route at 10 m/s: 17.5 s at most
    err = _error(BASE + "duration: 20\n")
    _expect(err, 8, "duration", "20 s at 10 m/s runs 200 m, past the route's end at 175 m")


def test_sensor_period_not_a_multiple_of_physics_step():
    # 1/1500 s = 0.667 ms is not a whole number of 1 ms steps
    err = _error(BASE + "sensors: {rate: 1500}\n")
    _expect(err, 8, "sensors.rate", "the sensors.rate period 1/1500 Hz = 0.000666667 s is not a"
                                    " whole multiple of physics_step 0.001 s")


def test_physics_step_change_breaks_the_default_rate():
    # default 1000 Hz = 1 ms against a 3 ms step: points at the field the file gives
    err = _error(BASE + "physics_step: 0.003\n")
    _expect(err, 8, "physics_step", "the sensors.rate period 1/1000 Hz = 0.001 s is not a"
                                    " whole multiple of physics_step 0.003 s")


def test_class_and_level_both_given():
    err = _error(BASE + "roughness:\n  guide: {psd: iso8608, class: A, level: 3e-6}\n")
    _expect(err, 9, "roughness.guide.level", "'class' and 'level' are mutually exclusive; give one")


def test_band_reversed():
    err = _error(BASE + "roughness:\n  running: {psd: lee2005}\n  band: [10, 0.01]\n")
    _expect(err, 10, "roughness.band",
            "must be [n_min, n_max] with n_min < n_max, got [10.0, 0.01]")


def test_parameter_of_another_psd():
    err = _error(BASE + "roughness:\n  guide: {psd: lee2005, waviness: 2}\n")
    _expect(err, 9, "roughness.guide.waviness",
            "psd lee2005 does not take 'waviness'; it takes: alpha, beta, exponent")


def test_unknown_segment_type():
    err = _error(BASE.replace("type: straight", "type: curve"))
    _expect(err, 5, "track.segments[0].type",
            "unknown segment type 'curve'; expected one of: straight, transition, circular")


def test_adjacent_transitions():
    text = BASE.replace("    - {type: circular", "    - {type: transition, length: 5}\n"
                                                 "    - {type: circular")
    err = _error(text)
    _expect(err, 7, "track.segments[2].type", "a transition cannot follow another transition;"
                                              " put a straight or circular segment between them")


def test_duplicate_key():
    err = _error(BASE + "speed: 12\n")
    _expect(err, 8, "speed", "duplicate key 'speed' (first given on line 2)")


def test_explicit_vehicle_file_must_exist(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text(BASE + "vehicle: params/missing.yaml\n")
    with pytest.raises(ScenarioError) as caught:
        load(path)
    expected = tmp_path.resolve() / "params" / "missing.yaml"
    assert (caught.value.line, caught.value.path) == (8, "vehicle")
    assert caught.value.message == f"file not found: {expected}"


def test_non_string_key():
    err = _error(BASE + "controller:\n  name: constant\n  params:\n    3: 1\n")
    _expect(err, 11, "controller.params", "keys must be strings, got 3")


def test_every_error_is_kept_and_the_first_in_file_order_raised():
    text = BASE.replace("speed: 10.0", "speed: -1").replace("radius: 150", "radius: -2")
    err = _error(text + "seed: -1\n")
    assert (err.line, err.path) == (2, "speed")
    assert [(p.line, p.path) for p in err.problems] == [
        (2, "speed"), (7, "track.segments[2].radius"), (8, "seed")]
    assert {tuple(e["loc"])[-1] for e in err.errors} == {"speed", "radius", "seed"}


def test_error_is_a_picklable_value_error():
    err = _error(BASE.replace("radius: 150", "radius: -200"))
    assert isinstance(err, ValueError)
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) and again.line == 7


# --- design rules: warnings, or errors with strict ------------------------------------------

SHORT = BASE.replace("transition, length: 25", "transition, length: 10")


def test_rule_finding_warns_with_file_line_and_path():
    with pytest.warns(ScenarioWarning) as caught:
        loads(SHORT, FILE)
    first = caught[0].message
    assert (first.file, first.line, first.path) == (FILE, 6, "track.segments[1].length")
    assert "eq. 2.15" in first.message and str(first).startswith(f"{FILE}:6 track.segments[1]")


def test_strict_turns_a_rule_warning_into_an_error():
    err = _error(SHORT + "  strict: true\n")
    assert (err.line, err.path) == (6, "track.segments[1].length")
    # eq. 2.15: 36^3 / (14 * 150) = 22.22 m
    assert "10.00 m is below the minimum transition length 22.22 m" in err.message


def test_lone_transition_between_straights_warns():
    text = BASE.replace("{type: circular, length: 100, radius: 150, cant: 0.068, hand: right}",
                        "{type: straight, length: 10}")
    with pytest.warns(ScenarioWarning, match=r"bad.yaml:6 track.segments\[1\].type: this"):
        loads(text, FILE)


# --- good input ------------------------------------------------------------------------------


@pytest.mark.filterwarnings("error::monorail_sim.scenario.ScenarioWarning")
def test_defaults_are_filled():
    s = loads(BASE, FILE)
    assert s.name == "test" and s.description == ""
    assert s.vehicle == SHIPPED_VEHICLE and s.vehicle.parts[-2:] == ("params", "vehicle.yaml")
    assert s.model == "full" and s.speed == 10.0
    assert s.track.strict is False and s.track.segments[2].radius == 150.0
    assert s.roughness is None
    assert (s.wind.speed, s.wind.direction_deg, s.wind.gust) == (0.0, 90.0, None)
    assert [(t.model, t.params) for t in (s.tires.running, s.tires.guide, s.tires.stabilizing)] == [
        ("fiala", {}), ("linear", {}), ("linear", {})]
    assert s.preload == 9750.0
    assert (s.controller.name, s.controller.params) == ("passive", {})
    assert (s.sensors.rate, s.sensors.noise) == (1000.0, "none")
    assert (s.physics_step, s.settle, s.duration, s.seed) == (0.001, 2.0, "to_end", 0)
    assert (s.outputs.mcap, s.outputs.rerun, s.outputs.pose_rate) == (True, True, 50.0)
    assert s.metrics.region is None
    # 50 + 25 + 100 m at 10 m/s
    assert s.route_length == 175.0 and s.end_time == pytest.approx(17.5)


def test_tire_shorthand_equals_long_form():
    short = loads(BASE + "tires: {running: magic_formula, guide: fiala}\n")
    long = loads(BASE + "tires:\n  running: {model: magic_formula, params: {}}\n"
                        "  guide: {model: fiala}\n  stabilizing: {model: linear, params: {}}\n")
    assert short.tires == long.tires
    assert short.model_dump() == long.model_dump()


def test_controller_shorthand_equals_long_form():
    assert loads(BASE + "controller: constant\n").controller == loads(
        BASE + "controller: {name: constant, params: {}}\n").controller


def test_exponent_floats_without_a_dot_are_numbers():
    s = loads(BASE + "roughness:\n  running: {psd: iso8608, level: 3e-6}\n")
    assert s.roughness.running.level == 3e-6


def test_roughness_dump_is_the_plain_config():
    s = loads(BASE + "roughness:\n  running: {psd: iso8608, class: B, right: 2.0e-6}\n"
                     "  guide: {psd: lee2005, beta: 0.4}\n  n_components: 64\n")
    assert s.roughness.to_config() == {
        "running": {"psd": "iso8608", "class": "B", "right": 2.0e-6},
        "guide": {"psd": "lee2005", "beta": 0.4},
        "stabilizing": {"psd": "none"},
        "band": [0.01, 10.0],
        "n_components": 64,
    }
    from monorail_sim.track.roughness import Roughness

    built = Roughness.from_config(s.roughness.to_config(), s.seed)
    assert built.psd("stab_L") is None and built.psd("run_R").level == 2.0e-6


def test_vehicle_path_resolves_against_the_scenario_folder(tmp_path):
    (tmp_path / "params").mkdir()
    vehicle = tmp_path / "params" / "car.yaml"
    from monorail_sim.scenario.schema import SHIPPED_VEHICLE

    vehicle.write_text(SHIPPED_VEHICLE.read_text())  # a copy: the file must be a vehicle's
    path = tmp_path / "run.yaml"
    path.write_text(BASE + "vehicle: params/car.yaml\n")
    s = load(path)
    assert s.vehicle == vehicle.resolve()
    assert s.source_path == path.resolve() and s.source_text == path.read_text()


def test_metrics_region_and_wind_gust():
    s = loads(BASE + "metrics: {region: [10, 60.5]}\n"
                     "wind: {speed: 3, direction_deg: 270,"
                     " gust: {peak_speed: 12, start: 1, duration: 2}}\n")
    assert s.metrics.region == [10.0, 60.5]
    assert (s.wind.gust.profile, s.wind.gust.peak_speed) == ("chinese_hat", 12.0)


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.name for p in SCENARIOS])
def test_every_shipped_scenario_loads(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ScenarioWarning)
        s = load(path)
    assert isinstance(s, Scenario) and s.name == path.stem
    assert s.source_text.startswith("# Thesis")
    assert math.isfinite(s.end_time) and s.end_time > 0
    if s.model == "quarter_car":  # a road, no route
        assert not hasattr(s, "track") and s.road is not None
        return
    from monorail_sim.track.alignment import Alignment

    assert Alignment.from_segments(s.track.segments).length == pytest.approx(
        s.route_length)


def test_shipped_scenarios_are_the_thesis_cases():
    assert [p.stem for p in SCENARIOS] == [
        "thesis_fig2_9", "thesis_sec2_4_validation", "thesis_sec4_1",
        "thesis_sec4_2_1_roughness", "thesis_sec5_1_rig_road_blf",
        "thesis_sec5_4_iso_c_20ms_blf", "thesis_sec6_1_r060_passive", "thesis_sec6_1_r100_passive",
        "thesis_sec6_1_r200_blf", "thesis_sec6_1_r200_passive", "thesis_sec6_1_r300_passive",
        "thesis_sec6_2_wind_0ms", "thesis_sec6_2_wind_1ms", "thesis_sec6_2_wind_3ms",
        "thesis_sec6_2_wind_5ms"]


def _expected_findings(radius: float, speed_kmh: float = 54.0, cant_pct: float = 5.0,
                       transition: float = 30.0) -> list[str]:
    """The design-rule findings of a Sec. 6 route, from eq. 2.15 and 2.18 by hand."""
    found = []
    if transition < speed_kmh**3 / (14.0 * radius):  # eq. 2.15, both transitions
        found += ["track.segments[1].length", "track.segments[3].length"]
    standard = speed_kmh**2 / (1.27 * radius)  # eq. 2.18 [%]
    if standard > 12.0:  # the curve is too tight for the speed at the 12 % maximum
        found.append("track.segments[2].radius")
    if abs(cant_pct - min(standard, 12.0)) > 1.0:
        found.append("track.segments[2].cant")
    return sorted(found)


def test_only_the_sec6_routes_depart_from_the_rules():
    for path in SCENARIOS:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            sc = load(path)
        found = sorted(w.message.path for w in caught if w.category is ScenarioWarning)
        if path.stem.startswith(("thesis_sec6_1", "thesis_sec6_2")):
            # 15 m/s with 30 m transitions and 5 % cant, as the thesis ran it
            assert found == _expected_findings(sc.track.segments[2].radius), path.name
        else:
            assert found == [], path.name


def _field_paths(model, prefix=""):
    from monorail_sim.scenario.base import unwrap_annotation

    for name, info in model.model_fields.items():
        path = prefix + (info.alias or name)
        yield path
        kind = unwrap_annotation(info.annotation)
        if isinstance(kind, type) and hasattr(kind, "model_fields"):
            yield from _field_paths(kind, path + ".")


def test_schema_reference_covers_every_field():
    table = schema_reference()
    rows = [line for line in table.splitlines()[2:]]
    paths = [row.split(" | ")[0].removeprefix("| ") for row in rows]
    assert set(_field_paths(Scenario)) <= set(paths)
    for field in ("track.segments[].radius", "track.segments[].hand", "roughness.running.class"):
        assert field in paths
    radius = rows[paths.index("track.segments[].radius")]
    assert "| float > 0 | m | required | (circular only)" in radius
    assert all(row.count(" | ") == 4 for row in rows)


# --- overrides by field path -------------------------------------------------------------------


def test_parse_path():
    assert parse_path("track.segments[2].radius") == ("track", "segments", 2, "radius")
    assert parse_path("seed") == ("seed",)
    for bad in ("", "a..b", "a[x]", "[1]]"):
        with pytest.raises(ValueError):
            parse_path(bad)


def test_override_changes_fields_and_validates_again(tmp_path):
    path = tmp_path / "run.yaml"
    path.write_text(BASE)
    s = load(path)
    # R 160 m keeps both rules at 36 km/h: cant 6.8 % against 6.38 %, transition 25 m >= 20.8 m
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioWarning)
        changed = override(s, {"track.segments[2].radius": 160, "controller.name": "constant",
                               "sensors.rate": 500, "duration": 10})
    assert changed.track.segments[2].radius == 160.0 and s.track.segments[2].radius == 150.0
    assert (changed.controller.name, changed.sensors.rate, changed.duration) == (
        "constant", 500.0, 10.0)
    assert changed.source_path == s.source_path and changed.source_text == BASE
    with pytest.raises(ScenarioError) as caught:
        override(s, {"track.segments[2].radius": -1})
    assert str(caught.value) == f"{path.resolve()} track.segments[2].radius: must be > 0 m, got -1"
    with pytest.raises(ScenarioError, match=r"segments\[5\].radius: no list item \[5\] here"):
        override(s, {"track.segments[5].radius": 1})


def test_override_warns_on_rule_findings():
    s = loads(BASE)
    # R 400 m at 36 km/h: standard cant 36^2 / (1.27 * 400) = 2.55 %, 6.8 % is given
    with pytest.warns(ScenarioWarning, match=r"track.segments\[2\].cant: cant 6.80 %"):
        override(s, {"track.segments[2].radius": 400})


def test_public_docstrings_have_short_summaries():
    import monorail_sim.scenario as package

    for name in package.__all__:
        obj = getattr(package, name)
        doc = getattr(obj, "__doc__", None)
        if callable(obj) and doc and name != "Segment":
            summary = doc.strip().splitlines()[0]
            assert len(summary) < 64, (name, summary)
