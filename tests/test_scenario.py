"""Scenario files: what validates, and the located messages for what does not."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from grasp_cli.errors import ScenarioError
from grasp_cli.model.scenario import load_scenario

SCENARIOS = Path(__file__).resolve().parent.parent / "scenarios"

BULB = (SCENARIOS / "bulb.yaml").read_text()


def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(text)
    return path


def problems_for(tmp_path: Path, text: str) -> list[str]:
    with pytest.raises(ScenarioError) as info:
        load_scenario(write(tmp_path, text))
    return info.value.problems


def line_of(text: str, fragment: str) -> int:
    return next(i + 1 for i, line in enumerate(text.splitlines()) if fragment in line)


def test_shipped_bulb_validates() -> None:
    scn = load_scenario(SCENARIOS / "bulb.yaml")
    assert [t.name for t in scn.tasks] == ["a", "b"]
    assert scn.constants["R2"] == pytest.approx(20 * 3**0.5 / 2 - 18 / 3**0.5)


def test_unknown_key_is_located_and_gets_a_suggestion(tmp_path: Path) -> None:
    text = BULB.replace("      radius: R0\n", "      raduis: R0\n")
    problems = problems_for(tmp_path, text)
    joined = "\n".join(problems)
    assert f"s.yaml:{line_of(text, 'raduis')}:" in joined
    assert "object.parts[0].raduis: unknown key; did you mean 'radius'?" in joined
    assert "object.parts[0].radius: required field is missing" in joined


@pytest.mark.parametrize(
    ("old", "new", "field", "message"),
    [
        ("samples: 500", "samples: many", "tasks[0].samples", "valid integer"),
        ("samples: 500", "samples: 0", "tasks[0].samples", "greater than or equal to 1"),
        ("offset: 30 ", "offset: [30] ", "hand.palm.offset", "expected a number"),
        (
            "beta: {lo: 0, hi: pi/2}",
            "beta: {lo: 1, hi: 0}",
            "hand.fingers[0].beta",
            "lo must be less than hi",
        ),
        ("equal: [f1, f2, f3]", "equal: [f1, f2, f4]", "hand", "coupling names finger 'f4'"),
        ("part: head", "part: neck", "(top level)", "needs a sphere part"),
        ("part: head", "part: nose", "(top level)", "on part 'nose'"),
        ("mu: 0.2", "mu: -0.2", "friction.default.mu", "greater than or equal to 0"),
        ("edges: 10", "edges: 2", "friction.default.edges", "greater than or equal to 3"),
        ("force_limit: 10", "force_limit: 0", "friction.default.force_limit", "greater than 0"),
        ("step: pi/8", "step: 0", "placements[0].latitude.step", "greater than 0"),
        (
            "      - sin(sin(1.2*pi*t))",
            "      - t.__class__",
            "tasks[0].wrench[4]",
            "unexpected character '.'",
        ),
        (
            "      - sin(sin(1.2*pi*t))",
            "      - __import__('os')",
            "tasks[0].wrench[4]",
            "unexpected character",
        ),
        ("R0: 20 ", "R0: 1/0 ", "constants.R0", "not a finite number"),
        ("H0: 18 ", "H0: nope ", "constants.H0", "unknown name 'nope'"),
        ("radius: r}", "radius: -r}", "hand.fingers[0].tip.radius", "greater than 0"),
    ],
)
def test_bad_values_name_the_field(
    tmp_path: Path, old: str, new: str, field: str, message: str
) -> None:
    assert old in BULB
    text = BULB.replace(old, new, 1)
    joined = "\n".join(problems_for(tmp_path, text))
    assert f"{field}: " in joined
    assert message in joined
    assert "s.yaml:" in joined


def test_all_problems_are_reported_at_once(tmp_path: Path) -> None:
    text = BULB.replace("samples: 500", "samples: -1").replace("mu: 0.2", "mu: x")
    problems = problems_for(tmp_path, text)
    assert len(problems) == 3  # both tasks' samples and mu


def test_yaml_syntax_error_has_a_line(tmp_path: Path) -> None:
    text = BULB.replace("  parts:\n", "  parts: [\n", 1)
    (problem,) = problems_for(tmp_path, text)
    assert "YAML syntax error" in problem
    assert problem.startswith(str(tmp_path / "s.yaml") + ":")


def _yaml_inputs() -> list[Path]:
    root = Path(__file__).resolve().parent.parent
    files = [*root.glob("scenarios/**/*.yaml"), *root.glob("tests/**/*.yaml")]
    return sorted([*files, *root.glob("tests/golden/*.json")])


def test_libyaml_reads_every_shipped_file_as_pyyaml_does(monkeypatch: pytest.MonkeyPatch) -> None:
    """The fast parser gives the same values at the same lines and columns as PyYAML's own,
    on every scenario, batch, test input and golden plan shipped (or both refuse it)."""
    from grasp_cli.model import yaml_source

    assert yaml_source.FAST_LOADER is yaml.CSafeLoader  # PyYAML's wheels carry libyaml
    files = _yaml_inputs()
    assert len(files) > 100
    for path in files:
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            assert path.name.endswith("_latin1.yaml"), path  # the corpus's files not in UTF-8
            continue
        read = []
        for loader in (yaml.CSafeLoader, yaml.SafeLoader):
            monkeypatch.setattr(yaml_source, "FAST_LOADER", loader)
            try:
                read.append(yaml_source.load_yaml_with_marks(text, path.name))
            except ScenarioError as exc:
                read.append(exc.problems)
        assert read[0] == read[1], path


def test_a_syntax_error_keeps_pyyaml_s_message(tmp_path: Path) -> None:
    """libyaml refuses the tab without naming it; the message is PyYAML's, which does."""
    text = BULB.replace("  parts:\n", "  parts:\n\t", 1)
    with pytest.raises(yaml.YAMLError, match="that cannot start any token"):
        yaml.compose(text, Loader=yaml.CSafeLoader)
    (problem,) = problems_for(tmp_path, text)
    assert "found character '\\t' that cannot start any token" in problem
    assert problem.startswith(str(tmp_path / "s.yaml") + ":")


def test_duplicate_keys_are_errors(tmp_path: Path) -> None:
    text = BULB.replace("  R0: 20 ", "  R0: 20\n  R0: 21 ", 1)
    (problem,) = problems_for(tmp_path, text)
    assert "duplicate key 'R0'" in problem


def test_degenerate_polytope_is_a_located_error(tmp_path: Path) -> None:
    data = yaml.safe_load(BULB)
    data["object"]["parts"].append(
        {
            "name": "flat",
            "kind": "polytope",
            "vertices": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]],
        }
    )
    joined = "\n".join(problems_for(tmp_path, yaml.safe_dump(data, sort_keys=False)))
    assert "object.parts[2]: " in joined and "span no volume" in joined


def test_missing_file_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match="cannot read the file"):
        load_scenario(tmp_path / "nope.yaml")


def test_fingerprint_ignores_tasks_but_not_the_hand(tmp_path: Path) -> None:
    base = load_scenario(SCENARIOS / "bulb.yaml").fingerprint()
    other_task = load_scenario(write(tmp_path, BULB.replace("samples: 500", "samples: 400")))
    assert other_task.fingerprint() == base
    other_hand = load_scenario(write(tmp_path, BULB.replace("offset: 30 ", "offset: 31 ")))
    assert other_hand.fingerprint() != base


def test_fields_added_later_keep_older_plans_stamp(tmp_path: Path) -> None:
    """A field added to the fingerprinted sections enters only when set: the shipped bulb's
    stamp is the one its plans carried before pads could give (friction.compliance), and
    setting a compliance changes it."""
    base = load_scenario(SCENARIOS / "bulb.yaml").fingerprint()
    assert base == "6cf1863829da57e5" + base[16:]
    soft = BULB.replace("force_limit: ", "compliance: 0.1, force_limit: ", 1)
    assert soft != BULB
    assert load_scenario(write(tmp_path, soft)).fingerprint() != base
