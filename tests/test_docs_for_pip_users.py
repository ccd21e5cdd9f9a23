"""The user docs work from an installed package: no source paths, the format one command away."""

from __future__ import annotations

import re
from pathlib import Path

from actionframes import cli
from actionframes.scenario import definition as scenario

ROOT = Path(__file__).resolve().parents[1]
USER_DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
# Folders of the checkout that an installed package does not have under these names.
SOURCE_PATH = re.compile(r"(?<![\w./-])(framework|plugins|robots)/")


def test_user_docs_name_no_source_paths():
    for doc in USER_DOCS:
        for number, line in enumerate(doc.read_text(encoding="utf-8").splitlines(), 1):
            assert not SOURCE_PATH.search(line), f"{doc.name}:{number}: {line.strip()}"


def test_the_source_path_check_catches_one():
    assert SOURCE_PATH.search("see `framework/scenario/definition.py`")
    assert not SOURCE_PATH.search("examples/plugin_example/ and actionframes.plugins.tasks")


def test_help_format_prints_the_scenario_format(capsys):
    assert cli.main(["run", "--help-format"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(cli.plain_text(scenario.__doc__.strip()))
    for table in ("[robot]", "[simulation]", "[[objects]]", "[[tasks]]", "[[criteria]]", "[validators]", "[render]"):
        assert table in out, table
    assert "``" not in out and ":class:" not in out and ":func:" not in out and "::\n" not in out  # plain text
    assert "ScenarioError whose" in out and "(load, parse)" in out  # roles read as their text
    from actionframes.physics.validators import VALIDATORS

    for name, cls in VALIDATORS.items():  # every validator's keys with their defaults
        section = out.split(f"\n  {name}\n", 1)[1].split("\n\n", 1)[0]
        validator = cls()
        for key in (
            ("min_cop_margin", "max_slip", "sole_height", "grace", "feet")
            if name == "balance"
            else ("max_joint_error", "max_base_error", "max_base_rotation")
            if name == "tracking"
            else ("allowed", "pairs", "min_distance", "max_distance")
        ):
            assert f"    {key} = " in section, (name, key)
            if isinstance(getattr(validator, key, None), float):
                assert f"    {key} = {getattr(validator, key)!r}\n" in section, (name, key)


def test_plain_text_reads_roles_as_their_text():
    assert (
        cli.plain_text(
            ":class:`~actionframes.errors.ScenarioError` and :func:`load <a.load>`, "
            ":mod:`actionframes.scenario.definition`, ``x = 1``; format::"
        )
        == "ScenarioError and load, actionframes.scenario.definition, x = 1; format:"
    )


def test_run_help_points_to_the_format_and_the_new_options(capsys):
    assert cli.main(["run", "--help"]) == 0
    out = " ".join(capsys.readouterr().out.split())
    assert "--help-format" in out and "--html" in out and ".gif" in out


def test_run_without_a_scenario_says_what_it_needs(capsys):
    assert cli.main(["run"]) == 2
    err = capsys.readouterr().err
    assert "SCENARIO" in err and "--help-format" in err
