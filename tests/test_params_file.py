"""The shared reader of parameter files: entries, key lines, strict groups."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from monorail_sim import params_file
from monorail_sim.params_file import ParameterError, build, parse, quantity, quantity_field


@dataclass(frozen=True)
class _Group:
    mass: float = quantity_field("kg")
    damping: float = quantity_field("N s/m", "nonnegative")


@dataclass(frozen=True)
class _File:
    group: _Group


GOOD = """\
group:
  mass: {value: 12.5, unit: kg, source: "thesis Table 1"}
  damping: {value: 0.0, unit: N s/m, source: "estimate: none measured"}
"""


def _read(text: str, **kw):
    data, ctx = parse(text, "p.yaml")
    return build(_File, data, "", ctx, top=_File, **kw), ctx


def test_a_good_file_gives_values_sources_and_lines():
    values, ctx = _read(GOOD)
    assert values == {"group": _Group(12.5, 0.0)}
    assert ctx.sources == {"group.mass": "thesis Table 1",
                           "group.damping": "estimate: none measured"}
    assert {k: ctx.lines[k] for k in ("group", "group.mass", "group.damping",
                                      "group.damping.source")} == {
        "group": 1, "group.mass": 2, "group.damping": 3, "group.damping.source": 3}


@pytest.mark.parametrize("old, new, where, message", [
    ("unit: kg", "unit: g", "p.yaml:2 group.mass", "unit must be 'kg', got 'g'"),
    ("12.5", "-1.0", "p.yaml:2 group.mass", "must be > 0 kg, got -1"),
    ("value: 0.0", "value: -0.5", "p.yaml:3 group.damping", "must be >= 0 N s/m, got -0.5"),
    ("12.5", "1e6", "p.yaml:2 group.mass", "write 1.0e+6"),
    ("12.5", ".nan", "p.yaml:2 group.mass", "value must be finite"),
    ('"thesis Table 1"', '"my guess"', "p.yaml:2 group.mass",
     "source must start with 'thesis', 'estimate:' or 'calibrated:'"),
    ('"estimate: none measured"', '"estimate:  "', "p.yaml:3 group.damping",
     "'estimate:' needs a reason"),
    (", source: \"thesis Table 1\"", "", "p.yaml:2 group.mass.source", "missing key"),
    ("unit: kg,", "unit: kg, note: x,", "p.yaml:2 group.mass.note", "unknown key"),
    ("  damping:", "  dampin:", "p.yaml:3 group.dampin", "unknown key (expected one of: mass, "
                                                          "damping)"),
    ("  mass: {value: 12.5, unit: kg, source: \"thesis Table 1\"}", "  mass: 12.5",
     "p.yaml:2 group.mass", "must be a mapping {value, unit: kg, source}"),
])
def test_bad_entries_name_file_line_and_key(old, new, where, message):
    with pytest.raises(ParameterError) as info:
        _read(GOOD.replace(old, new))
    assert str(info.value).startswith(where) and message in str(info.value)


def test_a_missing_key_is_reported_on_its_group_line():
    text = "group:\n  mass: {value: 1.0, unit: kg, source: thesis}\n"
    with pytest.raises(ParameterError, match=r"^p.yaml:1 group.damping: missing key"):
        _read(text)


def test_duplicate_keys_and_bad_yaml_are_errors():
    with pytest.raises(ParameterError, match=r"p.yaml:3 group.mass: duplicate key \(first at "
                                             r"line 2\)"):
        parse(GOOD.replace("  damping:", "  mass:"), "p.yaml")
    with pytest.raises(ParameterError, match="p.yaml:3: invalid YAML"):
        parse("group:\n  mass: {value: [\n", "p.yaml")


def test_other_sources_and_error_types():
    class TableError(ParameterError):
        pass

    text = GOOD.replace('"thesis Table 1"', '"literature: Spencer 1997"')
    with pytest.raises(ParameterError, match="source must start with 'thesis', 'estimate:' or"):
        _read(text)
    values, _ = _read(text, sources=("thesis", "literature:", "estimate:"))
    assert values["group"].mass == 12.5
    data, ctx = parse("rows:\n  - {x: 1}\n  - {x: 2}\n", "t.yaml", TableError)
    error = ctx.error("rows[1].x.value", "bad")  # no line of its own: the enclosing item's
    assert isinstance(error, TableError) and str(error) == "t.yaml:3 rows[1].x.value: bad"
    assert quantity({"value": 3, "unit": "m", "source": "thesis"}, "a", "m", ctx,
                    rule="any") == 3.0
    assert params_file.read_text is not None
    with pytest.raises(TableError, match="cannot read file"):
        params_file.read_text("/nonexistent/file.yaml", TableError)
