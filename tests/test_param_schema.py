"""The parameter schema (furscene.fur.schema) is the one source of FurParams' fields, the command
line's options and help, params_from_args, the validation, the viewer's parameter keys and HUD and
the per-parameter uniforms: a new entry appears in all of them, and nothing else lists them."""
from __future__ import annotations

import argparse
import dataclasses
import types

import pytest

from furscene.app.keys import KEY_BINDINGS, hud_fields, parameter_keys
from furscene.app.options import add_fur_options, params_from_args
from furscene.fur.params import FurParams, ParameterError, params_class
from furscene.fur.schema import GROUPS, SCHEMA, STRANDS, Key, Param, schema_errors
from furscene.fur.scope import SCOPES
from furscene.render.pattern import param_uniforms, set_param_uniforms


def test_furparams_fields_are_the_schema_entries():
    assert schema_errors() == []
    fields = dataclasses.fields(FurParams)
    assert [f.name for f in fields] == [p.name for p in SCHEMA]
    assert [f.default for f in fields] == [p.default for p in SCHEMA]
    assert FurParams().as_dict() == {p.name: p.default for p in SCHEMA}
    assert {p.group for p in SCHEMA} == set(GROUPS)
    assert SCOPES == {p.name: p.scope for p in SCHEMA if p.scope is not None}


def test_a_bad_schema_is_told_entry_by_entry():
    bad = SCHEMA + (Param("layers", "float", 2.0, "again", "quality", low=0.0, high=1.0),
                    Param("fuzz", "float", 0.5, "no range", "look"),
                    Param("fizz", "choice", "a", "nothing to choose", "nowhere"))
    errors = schema_errors(bad)
    assert any(e.startswith("layers: twice") for e in errors)
    assert any(e.startswith("layers: default layers must be <= 1") for e in errors)
    assert any(e.startswith("fuzz: a number needs a range") for e in errors)
    assert any(e.startswith("fizz: kind") for e in errors)


def _parser(schema=SCHEMA):
    p = argparse.ArgumentParser()
    add_fur_options(p, schema)
    return p


def test_every_option_is_its_schema_entry():
    parser = _parser()
    by_flag = {o: a for a in parser._actions for o in a.option_strings}
    for p in SCHEMA:
        if p.option is None:
            continue
        flag = ("--no-" + p.option[2:]) if p.kind == "bool" and p.default else p.option
        action = by_flag[flag]
        assert action.dest == p.name
        if p.kind in ("int", "float"):
            assert p.range_text() in action.help and p.unit in action.help, p.name
        if p.kind == "choice":
            assert tuple(action.choices) == p.choices
        if p.scope is not None:
            assert f"(only with {p.scope.where})" in action.help, p.name
    # the defaults give the default parameters, every field read from the options
    assert params_from_args(parser.parse_args([])) == FurParams()


def test_every_parameter_key_is_a_schema_key():
    bound = [(b.key, b.params) for b in KEY_BINDINGS if b.params and b.params != ("base_color", "tip_color")]
    assert bound == [(k.key, (p.name,)) for p in SCHEMA for k in p.keys]


def test_the_hud_shows_only_what_acts_with_the_pattern():
    strands = hud_fields(FurParams())
    assert "freq" not in strands and "noise" not in strands and "aa " not in strands
    assert "layers 30" in strands and "length 0.080" in strands and "gust 0.80" in strands
    report = hud_fields(FurParams(pattern="report", wind=False))
    assert "freq 300" in report and "noise on" in report and "aa off" in report
    assert "wind off" in report and "gust" not in report


class _Program:
    def __init__(self, names):
        self.names, self.set = names, {}

    def set_uniform(self, name, value):
        if name in self.names:
            self.set[name] = value


def test_the_uniforms_set_are_the_schema_entries_values():
    p = FurParams(strand_taper=0.7, specular2=2.0, base_color=(0.1, 0.2, 0.3))
    program = _Program({"u_strand_taper", "u_specular2", "u_base_color", "u_layers"})
    set_param_uniforms(program, p)
    assert program.set == {"u_strand_taper": 0.7, "u_specular2": 2.0, "u_base_color": (0.1, 0.2, 0.3)}


# a hair parameter the package does not have: one entry, and everything else follows
FRIZZ = Param("strand_frizz", "float", 0.0, "sideways frizz of a hair's tip", "look", unit="hair spacings",
              low=0.0, high=0.5, scope=STRANDS, uniform="u_strand_frizz", hud="frizz {:.2f}",
              keys=(Key("Z", "Z", "more frizz (+0.05)", "add", 0.05, 0.0, 0.5),))


def test_a_new_schema_entry_appears_in_every_generated_place(capsys):
    schema = SCHEMA + (FRIZZ,)
    assert schema_errors(schema) == []
    Params = params_class(schema)
    # its field, default and validation (one line naming it)
    assert Params().strand_frizz == 0.0 and Params(strand_frizz=0.25).strand_frizz == 0.25
    with pytest.raises(ParameterError, match=r"^strand_frizz must be <= 0.5, got 0.9$"):
        Params(strand_frizz=0.9)
    # its option, with the unit, the range and the pattern in the help, read by params_from_args
    parser = _parser(schema)
    parser.print_help()
    help_text = " ".join(capsys.readouterr().out.split())
    assert ("--strand-frizz STRAND_FRIZZ sideways frizz of a hair's tip; in [0, 0.5] hair spacings (default 0) "
            "(only with --pattern strands)") in help_text
    p = params_from_args(parser.parse_args(["--strand-frizz", "0.2"]), Params)
    assert p.strand_frizz == 0.2 and p.replace(layers=3).strand_frizz == 0.2
    with pytest.raises(ParameterError, match="strand_frizz must be >= 0"):
        params_from_args(parser.parse_args(["--strand-frizz", "-1"]), Params)
    # its key and its HUD label (shown with the strands only)
    (key,) = [b for b in parameter_keys(schema) if b.key == "Z"]
    viewer = types.SimpleNamespace(params=p)
    viewer.set_params = lambda **c: setattr(viewer, "params", viewer.params.replace(**c))
    key.action(viewer)
    assert viewer.params.strand_frizz == pytest.approx(0.25)
    assert "frizz 0.25" in hud_fields(viewer.params)
    assert "frizz" not in hud_fields(viewer.params.replace(pattern="report"))
    # its uniform
    program = _Program({"u_strand_frizz"})
    set_param_uniforms(program, viewer.params, param_uniforms(schema))
    assert program.set == {"u_strand_frizz": pytest.approx(0.25)}
