"""The recording reader: columns by name, empty fields, errors that name the file, the schema file."""
import json
import os

import numpy as np
import pytest

import synth
from gpt_analysis import schema as S
from gpt_analysis import verification as V
from gpt_analysis.recording import RecordingError, find_trials, read_trial


def test_columns_are_selected_by_name_not_position(tmp_path):
    cols, *_ = synth.make([50.0, 50.0])
    a = read_trial(synth.write(str(tmp_path / "a"), 1, cols))
    order = list(reversed(list(cols)))
    b = read_trial(synth.write(str(tmp_path / "b"), 1, cols, order=order))
    ra, rb = V.analyse_trial(a), V.analyse_trial(b)
    assert [e.t_onset_s for e in ra.episodes] == [e.t_onset_s for e in rb.episodes]
    assert ra.heel_strike_s == rb.heel_strike_s


def test_works_without_the_sensor_columns(tmp_path):
    cols, *_ = synth.make([50.0], with_sensor_columns=False)
    tr = read_trial(synth.write(str(tmp_path), 1, cols))
    assert not tr.has(S.LOAD_CELL_N)
    assert V.analyse_trial(tr).episodes[0].kind == "step"


def test_empty_sensor_fields_are_missing_values(tmp_path):
    cols, *_ = synth.make([50.0])
    tr = read_trial(synth.write(str(tmp_path), 1, cols))
    assert S.LOAD_CELL_N.name in tr.data.columns and not tr.has(S.LOAD_CELL_N)
    assert np.isnan(tr.col(S.SONAR_M)).all()
    assert tr.has(S.ENCODER_COUNTS)


def test_missing_required_column_is_named(tmp_path):
    cols, *_ = synth.make([50.0])
    del cols["brake_cmd_A"]
    p = synth.write(str(tmp_path), 1, cols)
    with pytest.raises(S.SchemaError, match=r"trial-0001.csv: missing column\(s\) brake_cmd_A"):
        read_trial(p)


def test_bad_number_names_line_and_column(tmp_path):
    cols, *_ = synth.make([50.0])
    p = synth.write(str(tmp_path), 1, cols)
    lines = open(p).read().split("\n")
    hdr = lines[0].split(",")
    row = lines[10].split(",")
    row[hdr.index("true_tension_N")] = "12x5"
    lines[10] = ",".join(row)
    open(p, "w").write("\n".join(lines))
    with pytest.raises(RecordingError, match=r"trial-0001.csv:11: column 'true_tension_N': not a number"):
        read_trial(p)


def test_short_row_is_an_error_but_a_cut_off_last_line_is_dropped(tmp_path):
    cols, *_ = synth.make([50.0])
    p = synth.write(str(tmp_path / "cut"), 1, cols, truncate_last=True)
    tr = read_trial(p)
    assert len(tr.data) == len(cols["t_s"]) - 1 and tr.notes == ["last line incomplete (dropped)"]
    p2 = synth.write(str(tmp_path / "short"), 1, cols)
    lines = open(p2).read().split("\n")
    lines[5] = ",".join(lines[5].split(",")[:5])
    open(p2, "w").write("\n".join(lines))
    with pytest.raises(RecordingError, match=r"trial-0001.csv:6: 5 fields, the header has 26"):
        read_trial(p2)


def test_missing_yaml_and_bad_paths_are_named(tmp_path):
    cols, *_ = synth.make([50.0])
    p = synth.write(str(tmp_path), 1, cols)
    os.remove(p[:-4] + ".yaml")
    with pytest.raises(RecordingError, match="trial-0001.yaml: missing"):
        read_trial(p)
    os.makedirs(tmp_path / "empty")
    with pytest.raises(RecordingError, match="no trial-\\*.csv"):
        find_trials([str(tmp_path / "empty")])
    with pytest.raises(RecordingError, match="nothere: no such file"):
        find_trials([str(tmp_path / "nothere")])


def _schema_entries():
    return [{"name": c.name, "unit": c.unit, "description": c.description, "sim_only": c.sim_only} for c in S.ALL]


def test_schema_file_agrees_with_this_module(tmp_path):
    assert S.check_against_schema_file(S.load_schema_file(_write(tmp_path, _schema_entries()))) == []


def test_schema_file_mismatches_are_reported(tmp_path):
    e = _schema_entries()
    e = [x for x in e if x["name"] != "true_grf_r_N"]
    for x in e:
        if x["name"] == "load_cell_N":
            x["unit"] = "kN"
        if x["name"] == "true_tension_N":
            x["sim_only"] = False
    problems = S.check_against_schema_file(S.load_schema_file(_write(tmp_path, e)))
    assert any("true_grf_r_N" in p and "not in the schema file" in p for p in problems)
    assert any("load_cell_N" in p and "kN" in p for p in problems)
    assert any("true_tension_N" in p and "sim_only" in p for p in problems)


def test_header_column_unknown_to_the_schema_is_an_error(tmp_path):
    schema = S.load_schema_file(_write(tmp_path, [x for x in _schema_entries() if x["name"] != "sonar_m"]))
    cols, *_ = synth.make([50.0])
    p = synth.write(str(tmp_path), 1, cols)
    with pytest.raises(S.SchemaError, match="not in the recording schema: sonar_m"):
        read_trial(p, schema)


def test_schema_lookup_env_then_share_dir(tmp_path, monkeypatch):
    monkeypatch.delenv(S.SCHEMA_ENV, raising=False)
    bindir = tmp_path / "prefix" / "bin"
    share = tmp_path / "prefix" / "share" / "gptd"
    bindir.mkdir(parents=True)
    share.mkdir(parents=True)
    script = bindir / "gpt-analyze"
    script.write_text("")
    assert S.default_schema_path(str(script)) is None
    f = _write(share, _schema_entries(), name=S.SCHEMA_FILE)
    assert S.default_schema_path(str(script)) == os.path.realpath(f)
    other = _write(tmp_path, _schema_entries(), name="other.json")
    monkeypatch.setenv(S.SCHEMA_ENV, other)
    assert S.default_schema_path(str(script)) == other
    monkeypatch.setenv(S.SCHEMA_ENV, str(tmp_path / "missing.json"))
    with pytest.raises(S.SchemaError, match="missing.json: no such file"):
        S.default_schema_path(str(script))


def test_bad_schema_file_is_named(tmp_path):
    p = tmp_path / "s.json"
    p.write_text("[{\"name\": \"t_s\"}]")
    with pytest.raises(S.SchemaError, match=r"s.json: entry \[0\]: missing key\(s\) unit, sim_only"):
        S.load_schema_file(str(p))
    p.write_text("{not json")
    with pytest.raises(S.SchemaError, match=r"s.json:1:2: not JSON"):
        S.load_schema_file(str(p))


def test_cli_checks_the_schema_from_the_environment(tmp_path, run_tool):
    cols, *_ = synth.make([50.0])
    synth.write(str(tmp_path / "rec"), 1, cols)
    good = _write(tmp_path, _schema_entries(), name="good.json")
    assert run_tool("gpt-analyze", str(tmp_path / "rec"), env={S.SCHEMA_ENV: good}).returncode == 0
    bad = _write(tmp_path, [x for x in _schema_entries() if x["name"] != "brake_cmd_A"], name="bad.json")
    out = run_tool("gpt-analyze", str(tmp_path / "rec"), env={S.SCHEMA_ENV: bad})
    assert out.returncode == 1 and "bad.json" in out.stderr and "brake_cmd_A" in out.stderr


def _write(d, entries, name="recording_schema.json"):
    p = os.path.join(str(d), name)
    with open(p, "w") as f:
        json.dump(entries, f)
    return p
