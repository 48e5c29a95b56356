"""Bad-input corpus, paths and configuration (issue 16, items 4, 5 and 6).

Every case is one of two classes:

* ``ERROR`` - "clear error, nothing trusted wrongly": an :class:`~emgsim.errors.EmgsimError` whose message is
  one line naming the file, the field and the value (workflow cases: Snakemake exits non-zero at parse time
  with that line and no ``Traceback``);
* ``ACCEPTED`` - "accepted and correct": the loader returns, and the value it returns is checked.

The cases run in-process against the loaders the workflow calls at parse time (``emgsim.config``,
``emgsim.emg.sheet.load_participants``, ``emgsim.study.scenarios.load_scenarios``,
``emgsim.biomech.model_config.read_model_config``, the YAML readers of the twin, claims and literature
files); three cases run ``snakemake -n`` on the tiny study (marked ``workflow``). The helpers are local to
this module (the other corpus modules keep their own).
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from emgsim.biomech.model_config import path_lengths_m, read_model_config
from emgsim.config import check_config_files, data_root, schema, validate_config
from emgsim.emg.sheet import load_participants
from emgsim.errors import ConfigError, EmgsimError, InputError, excerpt
from emgsim.study.scenarios import load_scenarios
from emgsim.yamlio import MAX_ALIASES, parse_yaml, read_yaml

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config" / "config.yaml"
MODEL = REPO / "config" / "model.yaml"
SCENARIOS = REPO / "config" / "scenarios.yaml"
TWIN = REPO / "config" / "twin.yaml"
SHEET = REPO / "config" / "participants.tsv"
REFERENCE = REPO / "src" / "emgsim" / "data" / "reference"

#: A short, recognisable first line of a file outside the project (stands for /etc/passwd's content).
SECRET = "root:x:0:0:root:/root:/bin/bash"


# ----------------------------------------------------------------------------------------------------------
# Helpers (this module's own)
# ----------------------------------------------------------------------------------------------------------
def assert_clear(err: BaseException, *needles: str) -> str:
    """An ERROR-class outcome: an EmgsimError of one line, naming every needle, without a traceback."""
    message = str(err)
    assert isinstance(err, EmgsimError), type(err)
    assert "\n" not in message, message
    assert "Traceback" not in message
    for needle in needles:
        assert needle in message, (needle, message)
    return message


def edited(text: str, old: str, new: str) -> str:
    assert text.count(old) == 1, old
    return text.replace(old, new)


@pytest.fixture()
def project(tmp_path: Path) -> Iterator[Path]:
    """A tiny project: the working directory holds data/raw/T01/trial01.csv (a stub: the sheet check reads
    no content) and config/participants.tsv with one row; a secret file lies outside the project."""
    root = tmp_path / "project"
    trial = root / "data" / "raw" / "T01" / "trial01.csv"
    trial.parent.mkdir(parents=True)
    trial.write_text("Biceps_EMG,Triceps_EMG,Goniometer\n0,0,10\n", encoding="utf-8")
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "valid.csv").write_text(trial.read_text(), encoding="utf-8")
    (outside / "passwd").write_text(SECRET + "\n", encoding="utf-8")
    (root / "config").mkdir()
    write_sheet(root, "data/raw/T01/trial01.csv")
    cwd = Path.cwd()
    os.chdir(root)
    try:
        yield root
    finally:
        os.chdir(cwd)


def write_sheet(root: Path, trials: str) -> Path:
    header, row = SHEET.read_text(encoding="utf-8").splitlines()[:2]
    cells = dict(zip(header.split("\t"), row.split("\t"), strict=True))
    cells.update(participant_id="T01", trials=trials, channels="BIClong=Biceps_EMG;TRIlong=Triceps_EMG")
    sheet = root / "config" / "participants.tsv"
    sheet.write_text(header + "\n" + "\t".join(cells[c] for c in header.split("\t")) + "\n", encoding="utf-8")
    return sheet


def shipped_config() -> dict[str, Any]:
    return yaml.safe_load(CONFIG.read_text(encoding="utf-8"))


# ----------------------------------------------------------------------------------------------------------
# Item 4: raw-file paths stay inside the study's data root
# ----------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "case, trials",
    [
        ("P01 traversal to a system file", "../../etc/passwd"),
        ("P02 traversal to a secret file next to the project", "../outside/passwd"),
        ("P03 traversal to a valid csv outside the project", "../outside/valid.csv"),
        ("P04 traversal hidden after a real folder", "data/raw/T01/../../../../outside/valid.csv"),
    ],
)
def test_trial_path_outside_the_data_root_is_an_error(project: Path, case: str, trials: str) -> None:
    """ERROR: naming the sheet, row, participant, column and the path; the file is never read or echoed."""
    sheet = write_sheet(project, trials)
    root = data_root({"raw_root": "."})
    with pytest.raises(InputError) as caught:
        load_participants(sheet, root=root)
    message = assert_clear(caught.value, str(sheet), "row 1", "'T01'", "column 'trials'", repr(trials))
    assert "outside the data root" in message
    assert "root:x" not in message


def test_trial_symlink_leading_outside_is_an_error(project: Path) -> None:
    """P05 ERROR: a symlink in data/raw pointing outside the project is followed (realpath) and refused."""
    link = project / "data" / "raw" / "T01" / "linked.csv"
    link.symlink_to(project.parent / "outside" / "valid.csv")
    sheet = write_sheet(project, "data/raw/T01/linked.csv")
    with pytest.raises(InputError) as caught:
        load_participants(sheet, root=data_root({"raw_root": "."}))
    assert_clear(caught.value, "column 'trials'", "'data/raw/T01/linked.csv'", "outside the data root")


def test_absolute_trial_path_is_an_error(project: Path) -> None:
    """P06 ERROR: an absolute trial path (even to an in-project file) is refused by the sheet check."""
    sheet = write_sheet(project, str(project / "data" / "raw" / "T01" / "trial01.csv"))
    with pytest.raises(InputError) as caught:
        load_participants(sheet, root=data_root({"raw_root": "."}))
    assert_clear(caught.value, "column 'trials'", "is absolute")


def test_in_project_paths_with_dotdot_and_symlinks_are_accepted(project: Path) -> None:
    """P07 ACCEPTED: '..' and a symlink that stay inside the data root; the sheet keeps the paths as written
    (relative: the manifest gets no machine-specific absolute path)."""
    (project / "data" / "raw" / "T01" / "alias.csv").symlink_to("trial01.csv")
    trials = "data/raw/T01/../T01/trial01.csv;data/raw/T01/alias.csv"
    sheet = write_sheet(project, trials)
    table = load_participants(sheet, root=data_root({"raw_root": "."}))
    assert table.loc["T01", "trials"] == trials
    assert not any(Path(t).is_absolute() for t in table.loc["T01", "trials"].split(";"))


@pytest.mark.parametrize(
    "case, raw_root, allow, needle",
    [
        ("P08 filesystem root", "/", False, "is the filesystem root"),
        ("P09 filesystem root, even when external roots are allowed", "/", True, "is the filesystem root"),
        ("P10 relative root outside the project", "../outside", False, "outside the project"),
        ("P11 absolute root outside the project", "{outside}", False, "allow_external_data_root: true"),
        ("P12 root that does not exist", "data/nope", False, "is not a folder"),
        ("P13 empty root", "", False, "expected a folder"),
    ],
)
def test_bad_raw_root_is_an_error(project: Path, case: str, raw_root: str, allow: bool, needle: str) -> None:
    """ERROR: naming raw_root and its value."""
    value = raw_root.format(outside=project.parent / "outside")
    config = {"raw_root": value, "allow_external_data_root": allow}
    with pytest.raises(ConfigError) as caught:
        data_root(config, source="config/config.yaml")
    assert_clear(caught.value, "config/config.yaml: raw_root", repr(value), needle)


def test_symlinked_raw_root_leading_outside_is_an_error(project: Path) -> None:
    """P14 ERROR: raw_root is a symlink inside the project to a folder outside: resolved, then refused."""
    (project / "external").symlink_to(project.parent / "outside")
    with pytest.raises(ConfigError) as caught:
        data_root({"raw_root": "external"})
    assert_clear(caught.value, "raw_root", "'external'", str((project.parent / "outside").resolve()))


def test_external_data_root_when_declared_is_accepted(project: Path) -> None:
    """P15 ACCEPTED: allow_external_data_root: true admits an absolute raw_root outside the project, and the
    trial files must still lie inside that root."""
    outside = project.parent / "outside"
    root = data_root({"raw_root": str(outside), "allow_external_data_root": True})
    assert root == outside.resolve()
    sheet = write_sheet(project, "valid.csv")
    assert list(load_participants(sheet, root=root)["participant_id"]) == ["T01"]
    sheet = write_sheet(project, "../project/data/raw/T01/trial01.csv")  # out of the declared root
    with pytest.raises(InputError) as caught:
        load_participants(sheet, root=root)
    assert_clear(caught.value, "column 'trials'", "outside the data root")


def test_in_project_roots_are_accepted(project: Path) -> None:
    """P16 ACCEPTED: '.', a sub-folder and an absolute path inside the project resolve to the right folder."""
    assert data_root({"raw_root": "."}) == project.resolve()
    assert data_root({"raw_root": "data/raw"}) == (project / "data" / "raw").resolve()
    assert data_root({"raw_root": str(project / "data")}) == (project / "data").resolve()


def test_error_excerpts_are_short_and_escaped() -> None:
    """P17 ACCEPTED: the excerpt helper (messages quoting a line of an in-scope file) cuts and escapes."""
    assert excerpt(SECRET, limit=8) == "'root:x:0'..."
    assert excerpt("a\x1b[2Jb") == repr("a\x1b[2Jb")
    assert len(excerpt("x" * 10_000)) < 70


# ----------------------------------------------------------------------------------------------------------
# Item 5: YAML strictness in every YAML file the project reads
# ----------------------------------------------------------------------------------------------------------
#: The project's YAML files and the loader that reads each (as the workflow or the package does).
def _load_twin(path: Path) -> Any:
    from emgsim.synth.twin import load_config

    return load_config(path)


def _load_claims(path: Path) -> Any:
    from emgsim.report.claims import load_claims

    return load_claims(path)


def _load_literature(path: Path) -> Any:
    from emgsim.reference import load_literature_tables

    return load_literature_tables(path)


def _load_config(path: Path) -> Any:
    return check_config_files([path], read_yaml(path))


YAML_FILES = {
    "config.yaml": (CONFIG, _load_config),
    "scenarios.yaml": (SCENARIOS, load_scenarios),
    "model.yaml": (MODEL, read_model_config),
    "twin.yaml": (TWIN, _load_twin),
    "claims.yaml": (REFERENCE / "claims.yaml", _load_claims),
    "literature_tables.yaml": (REFERENCE / "literature_tables.yaml", _load_literature),
}


def _copy(tmp_path: Path, name: str, text: str | None = None) -> Path:
    source, _ = YAML_FILES[name]
    path = tmp_path / source.name
    path.write_text(source.read_text(encoding="utf-8") if text is None else text, encoding="utf-8")
    return path


def _first_top_level_key(text: str) -> str:
    return next(line for line in text.splitlines() if line and line[0].isalpha() and ":" in line)


@pytest.mark.parametrize("name", list(YAML_FILES))
def test_shipped_yaml_files_are_accepted(tmp_path: Path, name: str) -> None:
    """Y01 ACCEPTED: every shipped YAML file passes its loader (scenarios.yaml with its templates)."""
    path = _copy(tmp_path, name)
    YAML_FILES[name][1](path)


@pytest.mark.parametrize("name", list(YAML_FILES))
def test_duplicate_top_level_key_is_an_error(tmp_path: Path, name: str) -> None:
    """Y02 ERROR: a repeated key (YAML keeps the last silently) names the file, the line and the key."""
    text = YAML_FILES[name][0].read_text(encoding="utf-8")
    line = _first_top_level_key(text)
    path = _copy(tmp_path, name, text + "\n" + line + "\n")
    key = line.split(":")[0]
    with pytest.raises(EmgsimError) as caught:
        YAML_FILES[name][1](path)
    assert_clear(caught.value, str(path), f"duplicate key {key!r}", "line ")


@pytest.mark.parametrize(
    "name, old, new, key",
    [
        (
            "config.yaml",
            "  bandpass_low_hz: 20.0 ",
            "  bandpass_low_hz: 20.0\n  bandpass_low_hz: 10.0 ",
            "bandpass_low_hz",
        ),
        ("model.yaml", "  rtol: 1.0e-8 ", "  rtol: 1.0e-8\n  rtol: 1.0e-3 ", "rtol"),
    ],
)
def test_duplicate_nested_key_is_an_error(tmp_path: Path, name: str, old: str, new: str, key: str) -> None:
    """Y03 ERROR: a repeated key inside a block."""
    path = _copy(tmp_path, name, edited(YAML_FILES[name][0].read_text(encoding="utf-8"), old, new))
    with pytest.raises(EmgsimError) as caught:
        YAML_FILES[name][1](path)
    assert_clear(caught.value, str(path), f"duplicate key {key!r}")


BILLION_LAUGHS = 'a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]\n' + "".join(
    f"{chr(98 + i)}: &{chr(98 + i)} [{','.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(8)
)


@pytest.mark.parametrize("name", [n for n in YAML_FILES if n != "scenarios.yaml"])
def test_billion_laughs_is_refused_at_the_first_anchor(tmp_path: Path, name: str) -> None:
    """Y04 ERROR: anchors/aliases are refused (before any expansion) in every file but scenarios.yaml."""
    path = _copy(tmp_path, name, BILLION_LAUGHS)
    with pytest.raises(EmgsimError) as caught:
        YAML_FILES[name][1](path)
    assert_clear(caught.value, str(path), "line 1", "anchors and aliases (&a / *a) are not allowed")


def test_billion_laughs_in_scenarios_is_refused_as_nested_aliases(tmp_path: Path) -> None:
    """Y05 ERROR: scenarios.yaml allows one level of templates, never an alias inside an anchored block."""
    path = _copy(tmp_path, "scenarios.yaml", BILLION_LAUGHS)
    with pytest.raises(EmgsimError) as caught:
        load_scenarios(path)
    assert_clear(caught.value, str(path), "line 2", "nested aliases are not allowed")


def test_too_many_aliases_in_scenarios_is_an_error(tmp_path: Path) -> None:
    """Y06 ERROR: the expansion is capped at MAX_ALIASES aliases per file."""
    text = "t: &t {op: scale}\nl: [" + ", ".join(["*t"] * (MAX_ALIASES + 1)) + "]\n"
    path = _copy(tmp_path, "scenarios.yaml", text)
    with pytest.raises(EmgsimError) as caught:
        load_scenarios(path)
    assert_clear(caught.value, str(path), f"more than {MAX_ALIASES} aliases")


@pytest.mark.parametrize("name", list(YAML_FILES))
def test_use_yte_key_is_refused(tmp_path: Path, name: str) -> None:
    """Y07 ERROR: __use_yte__ (Snakemake would evaluate the file as a template) is refused where emgsim reads
    the file itself."""
    path = _copy(tmp_path, name, "__use_yte__: true\n" + YAML_FILES[name][0].read_text(encoding="utf-8"))
    with pytest.raises(EmgsimError) as caught:
        YAML_FILES[name][1](path)
    assert_clear(caught.value, str(path), "'__use_yte__'", "YTE templates are not supported")


@pytest.mark.parametrize("name", list(YAML_FILES))
def test_invalid_yaml_names_the_file_and_line(tmp_path: Path, name: str) -> None:
    """Y08 ERROR: a syntax error names the file and the (1-based) line."""
    text = YAML_FILES[name][0].read_text(encoding="utf-8")
    path = _copy(tmp_path, name, text + "\nbroken: [1, 2\n")
    with pytest.raises(EmgsimError) as caught:
        YAML_FILES[name][1](path)
    assert_clear(caught.value, str(path), "line ", ": invalid YAML: ")


@pytest.mark.parametrize("value", ["1e6", "1.0e6", "5e-3", "-2E4"])
def test_yaml12_exponent_numbers_get_a_plain_message(tmp_path: Path, value: str) -> None:
    """Y09 ERROR: YAML 1.1 (PyYAML and Snakemake) reads 1e6 / 1.0e6 as text; say so and how to write it."""
    text = edited(
        CONFIG.read_text(encoding="utf-8"), "  mains_halfwidth_hz: 1.0 ", f"  mains_halfwidth_hz: {value} "
    )
    path = _copy(tmp_path, "config.yaml", text)
    with pytest.raises(ConfigError) as caught:
        check_config_files([path])
    assert_clear(caught.value, str(path), repr(value), "is read as text, not a number", "signed exponent")


def test_yaml11_exponent_numbers_and_quoted_text_are_accepted() -> None:
    """Y10 ACCEPTED: '1.0e+6' / '5.0e-3' are numbers; a quoted "1e6" stays text (and the schema decides)."""
    data = parse_yaml('a: 1.0e+6\nb: 5.0e-3\nc: "1e6"\nd: 1e6x\n', source="t.yaml")
    assert data == {"a": 1.0e6, "b": 5.0e-3, "c": "1e6", "d": "1e6x"}


def test_config_file_that_is_not_a_mapping_is_an_error(tmp_path: Path) -> None:
    """Y11 ERROR: a config file holding a list."""
    path = _copy(tmp_path, "config.yaml", "- participants\n- raw_root\n")
    with pytest.raises(ConfigError) as caught:
        check_config_files([path])
    assert_clear(caught.value, str(path), "expected a mapping", "list")


needs_libyaml = pytest.mark.skipif(not yaml.__with_libyaml__, reason="PyYAML built without libyaml")


@needs_libyaml
@pytest.mark.parametrize("name", list(YAML_FILES))
def test_libyaml_path_reads_what_the_python_parser_reads(name: str) -> None:
    """Y12 ACCEPTED: the strict rules on libyaml's parser (the fast path of parse_yaml) give the same data,
    key order and types included, as on PyYAML's pure-Python parser, for every shipped file."""
    from emgsim import yamlio

    templates = name == "scenarios.yaml"
    text = YAML_FILES[name][0].read_text(encoding="utf-8") + 'extra: [1.0e+6, "1e6", 1e6x, ~, yes, 0o17]\n'
    python = yaml.load(text, Loader=yamlio.TemplateLoader if templates else yamlio.StrictLoader)  # noqa: S506
    fast = yaml.load(text, Loader=yamlio._FAST_LOADERS[templates])  # noqa: S506
    assert repr(fast) == repr(python)


@needs_libyaml
@pytest.mark.parametrize(
    "templates, text, rule",
    [
        (False, "a: 1\nb: 2\na: 3\n", "duplicate key 'a'"),
        (False, "a: &x 1\nb: *x\n", "anchors and aliases (&x / *x) are not allowed"),
        (False, "a: {<<: {b: 1}}\n", "merge keys ('<<') are not allowed"),
        (False, "a: 1e6\n", "is read as text, not a number"),
        (True, BILLION_LAUGHS, "nested aliases are not allowed"),
    ],
)
def test_libyaml_path_applies_the_strict_rules_itself(templates: bool, text: str, rule: str) -> None:
    """Y13 ERROR: the fast path refuses each case by the same rule (not only through the fallback to the
    Python parser, which then words the message)."""
    from emgsim import yamlio

    with pytest.raises(yaml.YAMLError) as caught:
        yaml.load(text, Loader=yamlio._FAST_LOADERS[templates])  # noqa: S506
    assert rule in str(caught.value)
    with pytest.raises(ConfigError, match=re.escape(rule)):
        parse_yaml(text, source="t.yaml", templates=templates)


# ----------------------------------------------------------------------------------------------------------
# Item 5: config.yaml keys and bounds
# ----------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "case, path, value, needle",
    [
        ("C01 unknown top-level key", ["resample_dt_s"], 0.005, "'resample_dt_s' was unexpected"),
        ("C02 unknown key in a block", ["preprocess", "resample_dt"], 0.005, "'resample_dt' was unexpected"),
        ("C03 time step that exhausts memory", ["preprocess", "resample_dt_s"], 5e-9, "5e-09 is less than"),
        ("C04 number as text", ["preprocess", "envelope_cutoff_hz"], "1e6", "'1e6' is not of type 'number'"),
        ("C05 negative integer", ["io", "max_gap_samples"], -1, "-1 is less than the minimum of 0"),
        ("C06 boolean for a number", ["similarity_points"], True, "True is not of type 'integer'"),
        ("C07 raw_root not text", ["raw_root"], 3, "3 is not of type 'string'"),
        ("C08 external-root flag not boolean", ["allow_external_data_root"], "yes", "'yes' is not of type"),
        ("C16 unknown figure format", ["figure_formats"], ["png", "jpg"], "'jpg' is not one of ['png'"),
        ("C17 figure formats without png", ["figure_formats"], ["pdf"], "['pdf'] must include 'png'"),
    ],
)
def test_bad_config_values_are_an_error(case: str, path: list[str], value: Any, needle: str) -> None:
    """ERROR: naming the file, the key path and the value."""
    config = shipped_config()
    node = config
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ConfigError) as caught:
        validate_config(config, source="config/config.yaml")
    field = ".".join(path[:-1]) if "unexpected" in needle else ".".join(path)
    assert_clear(caught.value, "config/config.yaml: " + (field or "(top level)"), needle)


def _numeric_leaves(
    node: dict[str, Any], path: tuple[str, ...] = ()
) -> Iterator[tuple[tuple[str, ...], dict]]:
    """(key path, schema node) of every scalar number / integer property of the config schema."""
    for key, sub in node.get("properties", {}).items():
        if sub.get("type") in ("number", "integer"):
            yield (*path, key), sub
        elif sub.get("type") == "object":
            yield from _numeric_leaves(sub, (*path, key))


NUMERIC = list(_numeric_leaves(schema("config")))


@pytest.mark.parametrize("path, node", NUMERIC, ids=[".".join(p) for p, _ in NUMERIC])
def test_every_numeric_config_parameter_is_bounded(path: tuple[str, ...], node: dict) -> None:
    """C09 ERROR (one per parameter): a value beyond the schema's upper bound and one below its lower bound
    are refused, naming the key and the value; the shipped value lies within."""
    lower = node.get("minimum", node.get("exclusiveMinimum"))
    upper = node.get("maximum", node.get("exclusiveMaximum"))
    assert lower is not None and upper is not None, f"{'.'.join(path)} lacks a bound"
    for bad in (upper * 10 + 1, lower - abs(lower) - 1):
        bad = int(bad) if node["type"] == "integer" else float(bad)
        config = shipped_config()
        block = config
        for key in path[:-1]:
            block = block.setdefault(key, {})
        block[path[-1]] = bad
        with pytest.raises(ConfigError) as caught:
            validate_config(config, source="config/config.yaml")
        assert_clear(caught.value, "config/config.yaml: " + ".".join(path), repr(bad).rstrip("0").rstrip("."))
    validate_config(shipped_config())


@pytest.mark.parametrize(
    "case, path, value, needle",
    [
        (
            "C11 envelope cut-off at the simulation grid's Nyquist",
            ["preprocess", "envelope_cutoff_hz"],
            100.0,
            "preprocess.envelope_cutoff_hz: 100.0 Hz must be below the Nyquist frequency",
        ),
        (
            "C12 band-pass edges reversed",
            ["preprocess", "bandpass_low_hz"],
            500.0,
            "preprocess.bandpass_low_hz: 500.0 must be below preprocess.bandpass_high_hz (450.0)",
        ),
        (
            "C13 cycle-duration range reversed",
            ["segmentation", "cycle_duration_s"],
            [6.0, 1.0],
            "segmentation.cycle_duration_s: [6.0, 1.0] must be increasing",
        ),
        (
            "C14 tremor band reversed",
            ["outcomes", "tremor_band_hz"],
            [15.0, 3.0],
            "outcomes.tremor_band_hz: [15.0, 3.0] must be increasing",
        ),
        (
            "C15 calibration bound reversed",
            ["excitation_mapping", "bounds", "gain"],
            [1.0, 0.005],
            "excitation_mapping.bounds.gain: [1.0, 0.005] must have low <= high",
        ),
    ],
)
def test_inconsistent_config_values_are_an_error(
    tmp_path: Path, case: str, path: list[str], value: Any, needle: str
) -> None:
    """ERROR: the checks between values (check_config_files, as the Snakefile calls it), naming the key."""
    config = shipped_config()
    node = config
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ConfigError) as caught:
        check_config_files([CONFIG], config)
    assert_clear(caught.value, f"{CONFIG}: {needle}")


def test_shipped_config_with_overrides_is_accepted(tmp_path: Path) -> None:
    """C10 ACCEPTED: the shipped file re-read strictly, and the merged config (a --config override in range)
    validated, defaults filled."""
    config = shipped_config()
    config["preprocess"]["resample_dt_s"] = 1e-4
    check_config_files([CONFIG], config)
    assert validate_config(config)["preprocess"]["resample_dt_s"] == 1e-4
    assert validate_config(config)["allow_external_data_root"] is False


# ----------------------------------------------------------------------------------------------------------
# Item 6: model.yaml values end in one line at parse time
# ----------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "case, old, new, key, needle",
    [
        (
            "M01 step limit of 1",
            "max_num_steps: 100000",
            "max_num_steps: 1",
            "simulation.max_num_steps",
            "1 is less than the minimum of 1000",
        ),
        (
            "M02 zero tolerance",
            "rtol: 1.0e-8",
            "rtol: 0.0",
            "simulation.rtol",
            "0.0 is less than the minimum",
        ),
        (
            "M03 absurd tolerance",
            "atol: 1.0e-8",
            "atol: 10.0",
            "simulation.atol",
            "10.0 is greater than the maximum",
        ),
        (
            "M04 negative force",
            "max_isometric_force_n: 624.3",
            "max_isometric_force_n: -624.3",
            "muscles.BIClong.max_isometric_force_n",
            "-624.3 is less than",
        ),
        (
            "M05 force in mN",
            "max_isometric_force_n: 624.3",
            "max_isometric_force_n: 624300.0",
            "muscles.BIClong.max_isometric_force_n",
            "624300.0 is greater than the maximum of 10000",
        ),
        (
            "M06 fibre length in mm",
            "optimal_fiber_length_m: 0.1157",
            "optimal_fiber_length_m: 115.7",
            "muscles.BIClong.optimal_fiber_length_m",
            "115.7 is greater than",
        ),
        (
            "M07 zero time constant",
            "activation_time_constant_s: 0.015",
            "activation_time_constant_s: 0.0",
            "muscle_defaults.activation_time_constant_s",
            "0.0 is less than",
        ),
        (
            "M08 text for a number",
            "mass_kg: 1.534315",
            "mass_kg: heavy",
            "forearm.mass_kg",
            "'heavy' is not of type 'number'",
        ),
        (
            "M09 fit points beyond memory",
            "n_fit_points: 381",
            "n_fit_points: 100000000",
            "surrogate.n_fit_points",
            "100000000 is greater than",
        ),
        (
            "M10 reversed range",
            "range_deg: [0.0, 130.0]",
            "range_deg: [130.0, 0.0]",
            "elbow.range_deg",
            "lower 130.0 must be < upper 0.0",
        ),
        (
            "M11 range beyond a revolution",
            "range_deg: [0.0, 130.0]",
            "range_deg: [0.0, 400.0]",
            "elbow.range_deg.1",
            "400.0 is greater than",
        ),
        (
            "M12 tendon slack longer than the path",
            "tendon_slack_length_m: 0.2723",
            "tendon_slack_length_m: 0.5",
            "muscles.BIClong.tendon_slack_length_m",
            "0.5 m is not shorter than the musculotendon path",
        ),
        (
            "M13 tendon slack equal to the longest path",
            "tendon_slack_length_m: 0.0535",
            "tendon_slack_length_m: 0.1476",
            "muscles.BRA.tendon_slack_length_m",
            "always be slack",
        ),
    ],
)
def test_bad_model_values_are_one_line_at_parse_time(
    tmp_path: Path, case: str, old: str, new: str, key: str, needle: str
) -> None:
    """ERROR: read_model_config (called by workflow/rules/common.smk) names the file, key and value."""
    path = tmp_path / "model.yaml"
    path.write_text(edited(MODEL.read_text(encoding="utf-8"), old, new), encoding="utf-8")
    with pytest.raises(EmgsimError) as caught:
        read_model_config(path)
    assert_clear(caught.value, str(path), f"'{key}'", needle)


def test_tendon_slack_inside_the_path_range_is_accepted(tmp_path: Path) -> None:
    """M14 ACCEPTED: a slack length between the shortest and the longest path (taut over part of the range) is
    a modelling choice; the numpy path lengths equal the shipped model's range (BIClong 0.337-0.421 m)."""
    config = read_model_config(MODEL)
    lengths = path_lengths_m(config, [0.0, 130.0])["BIClong"]
    assert lengths.min() == pytest.approx(0.3373, abs=1e-4) and lengths.max() == pytest.approx(
        0.4212, abs=1e-4
    )
    path = tmp_path / "model.yaml"
    path.write_text(
        edited(
            MODEL.read_text(encoding="utf-8"), "tendon_slack_length_m: 0.2723", "tendon_slack_length_m: 0.40"
        ),
        encoding="utf-8",
    )
    assert read_model_config(path)["muscles"]["BIClong"]["tendon_slack_length_m"] == 0.40


# ----------------------------------------------------------------------------------------------------------
# Workflow level: Snakemake stops at parse time with the one line, no traceback (snakemake -n)
# ----------------------------------------------------------------------------------------------------------
def _dry_run(repo: Path, tiny_raw: Path, tmp_path: Path, edit) -> str:
    from conftest import make_tiny_study, run_snakemake

    workdir = make_tiny_study(repo, tiny_raw, tmp_path)
    edit(workdir)
    proc = run_snakemake(repo, workdir, "-n")
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0, output[-2000:]
    assert "Traceback" not in output and "Job stats" not in output, output[-3000:]
    return output


@pytest.mark.workflow
def test_workflow_duplicate_config_key(repo, tiny_raw, tmp_path) -> None:
    """W01 ERROR: a duplicate key in config/config.yaml (Snakemake keeps the last) stops the dry run."""

    def edit(workdir: Path) -> None:
        config = workdir / "config" / "config.yaml"
        config.write_text(config.read_text() + "raw_root: /\n")

    output = _dry_run(repo, tiny_raw, tmp_path, edit)
    assert "config/config.yaml: line " in output and "duplicate key 'raw_root'" in output, output[-2000:]


@pytest.mark.workflow
def test_workflow_invalid_config_yaml_names_file_and_line(repo, tiny_raw, tmp_path) -> None:
    """W02 ERROR: a YAML syntax error in config/config.yaml names the file and the line (Snakemake's own
    message names neither)."""

    def edit(workdir: Path) -> None:
        config = workdir / "config" / "config.yaml"
        config.write_text(config.read_text() + "broken: [1, 2\n")

    output = _dry_run(repo, tiny_raw, tmp_path, edit)
    assert "error: config/config.yaml: line " in output and "invalid YAML" in output, output[-2000:]


@pytest.mark.workflow
def test_workflow_trial_path_traversal(repo, tiny_raw, tmp_path) -> None:
    """W03 ERROR: a sheet trial path leaving the project stops the dry run, naming the sheet, the row and the
    column, without echoing the file."""
    secret = tmp_path / "passwd"
    secret.write_text(SECRET + "\n")

    def edit(workdir: Path) -> None:
        sheet = workdir / "config" / "participants.tsv"
        header, row = sheet.read_text().splitlines()[:2]
        cells = row.split("\t")
        cells[header.split("\t").index("trials")] = "../passwd"
        sheet.write_text(header + "\n" + "\t".join(cells) + "\n")

    work = tmp_path / "work"
    work.mkdir()
    output = _dry_run(repo, tiny_raw, work, edit)
    assert "participants.tsv: row 1" in output and "column 'trials'" in output, output[-2000:]
    assert "'../passwd'" in output and "outside the data root" in output
    assert "root:x" not in output
