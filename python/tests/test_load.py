"""Loading a mechanism, its attributes, and the spec errors with their locations."""

import re
from pathlib import Path

import numpy as np
import pytest

import parakin
from conftest import ROOT, SPECS

REFERENCE = ROOT / "model" / "specs" / "three_platform.toml"


def test_reference_robot():
    m = parakin.Mechanism.reference()
    assert m.name == "three_platform"
    assert (m.dof, m.n_actuators, m.n_redundant) == (5, 7, 2)
    assert m.coordinates == ["beta", "phi", "s", "psi", "theta"]
    assert isinstance(m.home, np.ndarray) and m.home.dtype == np.float64
    assert m.home.shape == (5,)
    assert m.compiled
    assert m.path == "model/specs/three_platform.toml"
    assert m.text == REFERENCE.read_text()
    assert "three_platform" in repr(m) and "compiled" in repr(m)


@pytest.mark.parametrize("spec", SPECS, ids=lambda p: p.stem)
def test_every_built_in_spec_is_compiled(spec: Path):
    by_path = parakin.Mechanism.from_spec(spec)
    by_str = parakin.Mechanism.from_spec(str(spec))
    by_text = parakin.Mechanism.from_text(spec.read_text(), str(spec))
    assert by_path.compiled and by_str.compiled and by_text.compiled
    assert by_path == by_text and by_path.name == by_str.name
    assert spec.stem in parakin.COMPILED
    assert len(by_path.coordinates) == by_path.dof == by_path.home.shape[0]
    assert by_path.n_redundant == by_path.n_actuators - by_path.dof


def test_an_edited_spec_is_interpreted():
    text = REFERENCE.read_text() + "\n# an edit: another hash\n"
    m = parakin.Mechanism.from_text(text)
    assert not m.compiled
    assert m.path == "<string>"
    assert m.dof == 5
    np.testing.assert_array_equal(m.home, parakin.Mechanism.reference().home)
    assert "interpreted" in repr(m)


def test_spec_error_has_its_location():
    text = REFERENCE.read_text().replace('name = "three_platform"', 'name = "three_platform"\nmass = 3', 1)
    with pytest.raises(parakin.SpecError) as caught:
        parakin.Mechanism.from_text(text, "edited.toml")
    e = caught.value
    assert isinstance(e, ValueError)
    line = text.splitlines().index("mass = 3") + 1
    assert (e.path, e.line, e.column) == ("edited.toml", line, 1)
    assert "mass" in e.message
    assert e.hint is not None
    assert str(e).startswith(f"edited.toml:{line}:1: error: ")
    assert len(e.diagnostics) >= 1
    d = e.diagnostics[0]
    assert (d.path, d.line, d.column, d.message, d.hint) == (e.path, e.line, e.column, e.message, e.hint)
    assert str(d) == d.one_line == str(e).splitlines()[0]


def test_every_diagnostic_is_reported():
    # Two negative masses: validation reports both.
    text = re.sub(r"(?m)^mass = ([0-9.]+)", r"mass = -\1", REFERENCE.read_text(), count=2)
    with pytest.raises(parakin.SpecError) as caught:
        parakin.Mechanism.from_text(text, "two.toml")
    lines = [d.line for d in caught.value.diagnostics]
    assert len(lines) == 2 and lines == sorted(lines)
    assert str(caught.value).count("two.toml:") == 2


def test_spec_error_matches_the_command_line(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(REFERENCE.read_text().replace("mass = ", "mass = -", 1))
    with pytest.raises(parakin.SpecError) as caught:
        parakin.Mechanism.from_spec(bad)
    with pytest.raises(AssertionError) as failed:
        cli("eval", "--spec", bad)
    assert caught.value.diagnostics[0].one_line in str(failed.value)


def test_unreadable_files():
    with pytest.raises(FileNotFoundError):
        parakin.Mechanism.from_spec(ROOT / "no" / "such.toml")


def test_not_utf8(tmp_path):
    spec = tmp_path / "latin1.toml"
    spec.write_bytes(b"[mechanism]\nname = \"caf\xe9\"\n")
    with pytest.raises(parakin.SpecError) as caught:
        parakin.Mechanism.from_spec(spec)
    assert caught.value.path == str(spec)
    assert caught.value.line == 2


def test_mechanism_is_not_built_directly():
    with pytest.raises(TypeError):
        parakin.Mechanism("three_platform")  # type: ignore[arg-type]


def test_the_package_is_typed():
    from importlib import resources

    files = resources.files("parakin")
    assert (files / "py.typed").is_file()
    assert (files / "_parakin.pyi").is_file()
    assert parakin.__version__
