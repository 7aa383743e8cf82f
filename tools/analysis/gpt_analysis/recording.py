"""Reading gptd trial recordings (docs/recording.md): trial-NNNN.csv + trial-NNNN.yaml.

Columns are selected by name from the header (gpt_analysis.schema); an empty
field is a missing value. Inputs are only ever opened for reading.
"""
from __future__ import annotations

import glob
import os
from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import pandas as pd
import yaml

from . import schema as S


class RecordingError(ValueError):
    """A recording cannot be analysed; the message names the file (and line or column)."""


@dataclass
class Trial:
    csv_path: str
    yaml_path: Optional[str]
    meta: dict
    data: pd.DataFrame
    notes: list = field(default_factory=list)

    # -- columns ----------------------------------------------------------
    def has(self, col: S.Column) -> bool:
        """The column is in the header and has at least one non-empty field."""
        return col.name in self.data.columns and bool(self.data[col.name].notna().any())

    def col(self, col: S.Column) -> np.ndarray:
        if col.name not in self.data.columns:
            raise RecordingError(f"{self.csv_path}: missing column '{col.name}'")
        return self.data[col.name].to_numpy(dtype=float) if col not in S.TEXT else self.data[col.name].to_numpy()

    @property
    def t(self) -> np.ndarray:
        return self.col(S.T_S)

    # -- metadata ----------------------------------------------------------
    def _get(self, *keys, default=None):
        node = self.meta
        for k in keys:
            if not isinstance(node, dict) or k not in node:
                return default
            node = node[k]
        return node

    @property
    def backend(self) -> str:
        return str(self._get(S.META_BACKEND, default="unknown"))

    @property
    def is_sim(self) -> bool:
        return self.backend == "sim"

    @property
    def profile(self) -> str:
        return str(self._get(S.META_CONFIG, S.META_CONFIG_PROFILE, default="gpt"))

    @property
    def subject(self) -> Optional[int]:
        v = self._get(S.META_OPERATOR, S.META_OPERATOR_SUBJECT)
        return int(v) if v is not None else None

    @property
    def intended_force_N(self) -> Optional[float]:
        v = self._get(S.META_OPERATOR, S.META_OPERATOR_FORCE_N)
        return float(v) if v is not None else None

    @property
    def scenario_name(self) -> Optional[str]:
        v = self._get(S.META_SCENARIO_NAME)
        return str(v) if v is not None else None

    @property
    def body_mass_kg(self) -> Optional[float]:
        v = self._get(S.META_SCENARIO, S.META_SCENARIO_SUBJECT, S.META_SCENARIO_MASS_KG)
        return float(v) if v is not None else None

    @property
    def spool_radius_m(self) -> Optional[float]:
        v = self._get(S.META_CONFIG, S.META_CONFIG_SPOOL, S.META_CONFIG_SPOOL_RADIUS_M)
        return float(v) if v is not None else None

    @property
    def haptic(self) -> Optional[str]:
        """Haptic element of the trial: the recorded column if present, else the
        scenario's Start command at the trial's start time."""
        if self.has(S.HAPTIC):
            vals = self.col(S.HAPTIC)
            vals = vals[~np.isnan(vals)]
            if len(vals):
                return HAPTIC_NAMES.get(int(np.round(np.median(vals))), str(int(np.median(vals))))
        script = self._get(S.META_SCENARIO, S.META_SCENARIO_SCRIPT, default=[]) or []
        t0 = self._get(S.META_START, "t_s")
        best = None
        for cmd in script:
            if isinstance(cmd, dict) and cmd.get("command") == "start":
                if t0 is None or float(cmd.get("t_s", 0)) <= float(t0) + 1e-6:
                    best = cmd
        if best is not None:
            return str(best.get(S.META_SCENARIO_HAPTIC, "free_space"))
        return None

    @property
    def name(self) -> str:
        return os.path.basename(self.csv_path)


HAPTIC_NAMES = {0: "free_space", 1: "constant_force", 2: "spring", 3: "damper"}


def find_trials(paths: list[str]) -> list[str]:
    """Trial CSV files named by PATHs (files, or directories holding trial-*.csv)."""
    out = []
    for p in paths:
        if os.path.isdir(p):
            found = sorted(glob.glob(os.path.join(p, "trial-*.csv")))
            if not found:
                raise RecordingError(f"{p}: no trial-*.csv in this directory")
            out.extend(found)
        elif os.path.isfile(p):
            if not p.endswith(".csv"):
                raise RecordingError(f"{p}: not a trial CSV (expected trial-NNNN.csv or a directory)")
            out.append(p)
        else:
            raise RecordingError(f"{p}: no such file or directory")
    return out


def _read_meta(csv_path: str) -> tuple[Optional[str], dict]:
    yaml_path = os.path.splitext(csv_path)[0] + ".yaml"
    if not os.path.isfile(yaml_path):
        raise RecordingError(f"{yaml_path}: missing (the trial's metadata file, written next to {csv_path})")
    try:
        with open(yaml_path, encoding="utf-8") as f:
            meta = yaml.safe_load(f)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"{yaml_path}:{mark.line + 1}:{mark.column + 1}" if mark else yaml_path
        raise RecordingError(f"{where}: not valid YAML: {getattr(e, 'problem', e)}") from None
    if not isinstance(meta, dict):
        raise RecordingError(f"{yaml_path}: expected a mapping of trial metadata")
    fmt = meta.get(S.META_FORMAT)
    if fmt != S.META_FORMAT_VALUE:
        raise RecordingError(f"{yaml_path}: format '{fmt}', expected '{S.META_FORMAT_VALUE}'")
    return yaml_path, meta


def read_trial(csv_path: str, schema: Optional[dict] = None) -> Trial:
    yaml_path, meta = _read_meta(csv_path)
    try:
        with open(csv_path, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise RecordingError(f"{csv_path}: cannot read: {e.strerror}") from None
    if not raw.strip():
        raise RecordingError(f"{csv_path}: empty file (no header row)")
    notes = []
    header = raw.split(b"\n", 1)[0].decode("utf-8", "replace").strip().split(",")
    S.check_header(header, csv_path, schema)
    try:
        df = pd.read_csv(csv_path, dtype=str, keep_default_na=False, na_filter=False)
    except pd.errors.ParserError as e:
        raise RecordingError(f"{csv_path}: malformed CSV: {e}") from None
    if not raw.endswith(b"\n") and len(df):
        # A recording cut off by a crash: at most the last line is incomplete.
        df = df.iloc[:-1]
        notes.append("last line incomplete (dropped)")
    # pandas pads a short row with empty fields: count the separators instead.
    lines = raw.split(b"\n")[1:1 + len(df)]
    for i, line in enumerate(lines):
        if line.count(b",") != len(header) - 1:
            raise RecordingError(f"{csv_path}:{i + 2}: {line.count(b',') + 1} fields, the header has {len(header)}")
    if len(df) == 0:
        raise RecordingError(f"{csv_path}: no data rows")
    out = {}
    for name in df.columns:
        col = df[name]
        if S.BY_NAME.get(name) in S.TEXT:
            out[name] = col.to_numpy()
            continue
        s = col.str.strip()
        num = pd.to_numeric(s.where(s != "", None), errors="coerce")
        bad = num.isna() & (s != "")
        if bad.any():
            i = int(np.argmax(bad.to_numpy()))
            raise RecordingError(f"{csv_path}:{i + 2}: column '{name}': not a number: '{s.iloc[i]}'")
        out[name] = num.to_numpy(dtype=float)
    data = pd.DataFrame(out)
    t = data[S.T_S.name].to_numpy()
    if np.isnan(t).any():
        i = int(np.argmax(np.isnan(t)))
        raise RecordingError(f"{csv_path}:{i + 2}: column 't_s': empty")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0)) + 1
        raise RecordingError(f"{csv_path}:{i + 2}: column 't_s': time does not increase")
    return Trial(csv_path, yaml_path, meta, data, notes)


def read_force_plate(csv_path: str) -> Optional[pd.DataFrame]:
    """A trial's force-plate file, trial-NNNN-plate.csv next to the trial
    (columns t_s, grf_r_N, grf_ur_N; gpt_analysis.schema.PLATE), or None."""
    path = os.path.splitext(csv_path)[0] + "-plate.csv"
    if not os.path.isfile(path):
        return None
    df = pd.read_csv(path)
    missing = [c.name for c in S.PLATE if c.name not in df.columns]
    if missing:
        raise RecordingError(f"{path}: missing column(s) {', '.join(missing)}")
    for c in S.PLATE:
        num = pd.to_numeric(df[c.name], errors="coerce")
        bad = num.isna() & df[c.name].notna()
        if bad.any():
            i = int(np.argmax(bad.to_numpy()))
            raise RecordingError(f"{path}:{i + 2}: column '{c.name}': not a number")
        df[c.name] = num
    return df
