"""Every recording column and metadata key the analysis tools use, in one place.

The trial CSV written by gptd (docs/recording.md) has a header row; columns are
selected by name, never by position, and an empty field is a missing value
(a device without that sensor). Columns are grouped here by what they are:

- BASE: written for every backend;
- SENSOR: raw sensor readings (load cell, sonar, encoder, walking angle,
  haptic element); a recording may lack the columns or leave fields empty;
- TRUTH: the virtual plant's ground truth (``--sim`` only).

When a machine-readable schema of the recording library is found
(``recording_schema.json``: a list of ``{name, unit, description, sim_only}``),
:func:`check_against_schema_file` checks that every column used here is
listed there with the same unit and the same sim-only flag, and that a
recording's header holds only columns the schema knows. The file is looked
up in the environment variable ``GPT_RECORDING_SCHEMA``, then at
``<directory of the running script>/../share/gptd/recording_schema.json``;
without it the tools rely on the header names alone.
"""
from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from typing import Iterable, Optional


@dataclass(frozen=True)
class Column:
    name: str
    unit: str
    description: str
    sim_only: bool = False


# --- trial CSV columns (docs/recording.md) ---------------------------------
T_S = Column("t_s", "s", "daemon time of the tick")
STATE = Column("state", "", "supervisor state after the tick (Fig. 3.6)")
R_STANCE = Column("r_stance", "0/1", "Ron: any resisted-side switch on, as the host received it (§3.3.4)")
UR_STANCE = Column("ur_stance", "0/1", "URon: any unresisted-side switch on, as the host received it")
SWITCHES = Column("switches", "mask", "12-bit switch mask the decision used")
LINK_AGE_S = Column("link_age_s", "s", "age of the newest foot-switch radio frame")
THETA_RAD = Column("theta_rad", "rad", "shaft angle since Start (+ = cable unwound)")
OMEGA_RAD_S = Column("omega_rad_s", "rad/s", "estimated shaft speed")
FORCE_DES_N = Column("force_des_N", "N", "desired cable force after the ramp")
BRAKE_CMD_A = Column("brake_cmd_A", "A", "brake coil current written to the backend")
MOTOR_CMD_A = Column("motor_cmd_A", "A", "motor current written to the backend")
FAULTS = Column("faults", "mask", "fault bit mask")

LOAD_CELL_N = Column("load_cell_N", "N", "load cell reading (cable tension at the harness or hand)")
SONAR_M = Column("sonar_m", "m", "sonar distance to the user")
ENCODER_COUNTS = Column("encoder_counts", "counts", "raw encoder count")
WALKING_ANGLE_RAD = Column("walking_angle_rad", "rad", "walking angle α (§3.7)")
HAPTIC = Column("haptic", "", "haptic element: 0 free space, 1 constant force, 2 spring, 3 damper")

TRUE_R_CONTACT = Column("true_r_contact", "0/1", "resisted foot truly on the ground", True)
TRUE_UR_CONTACT = Column("true_ur_contact", "0/1", "unresisted foot truly on the ground", True)
TRUE_TENSION_N = Column("true_tension_N", "N", "cable tension at the harness", True)
TRUE_PELVIS_X_M = Column("true_pelvis_x_m", "m", "pelvis (or hand) distance from the device", True)
TRUE_PELVIS_V_M_S = Column("true_pelvis_v_m_s", "m/s", "pelvis (or hand) speed, + away", True)
TRUE_GRF_R_N = Column("true_grf_r_N", "N", "resisted leg AP ground reaction force (+ propulsion)", True)
TRUE_GRF_UR_N = Column("true_grf_ur_N", "N", "unresisted leg AP ground reaction force", True)
TRUE_BRAKE_TORQUE_NM = Column("true_brake_torque_Nm", "N·m", "brake torque on the shaft", True)
TRUE_MOTOR_TORQUE_NM = Column("true_motor_torque_Nm", "N·m", "motor torque on the shaft", True)

BASE = (T_S, STATE, R_STANCE, UR_STANCE, SWITCHES, LINK_AGE_S, THETA_RAD, OMEGA_RAD_S, FORCE_DES_N,
        BRAKE_CMD_A, MOTOR_CMD_A, FAULTS)
SENSOR = (LOAD_CELL_N, SONAR_M, ENCODER_COUNTS, WALKING_ANGLE_RAD, HAPTIC)
TRUTH = (TRUE_R_CONTACT, TRUE_UR_CONTACT, TRUE_TENSION_N, TRUE_PELVIS_X_M, TRUE_PELVIS_V_M_S, TRUE_GRF_R_N,
         TRUE_GRF_UR_N, TRUE_BRAKE_TORQUE_NM, TRUE_MOTOR_TORQUE_NM)
ALL = BASE + SENSOR + TRUTH
BY_NAME = {c.name: c for c in ALL}

# Columns without which no trial can be analysed at all.
REQUIRED = (T_S, STATE, BRAKE_CMD_A)

# Columns that are not real numbers.
TEXT = (STATE,)

# --- force-plate CSV (pilot metrics from a rig's in-ground plates, §3.4.2) ---
# One row per sample; AP-GRF per leg, + = anterior (propulsion), − = braking.
PLATE_T_S = Column("t_s", "s", "time on the trial's clock (same t0 as the trial CSV)")
PLATE_GRF_R_N = Column("grf_r_N", "N", "resisted leg anterior-posterior GRF (+ propulsion)")
PLATE_GRF_UR_N = Column("grf_ur_N", "N", "unresisted leg anterior-posterior GRF (+ propulsion)")
PLATE = (PLATE_T_S, PLATE_GRF_R_N, PLATE_GRF_UR_N)

# --- trial YAML keys (docs/recording.md, "YAML") ---------------------------
META_FORMAT = "format"
META_FORMAT_VALUE = "gptd-trial/1"
META_STATUS = "status"
META_TRIAL = "trial"
META_CSV = "csv"
META_BACKEND = "backend"
META_CONTROL_PERIOD_S = "control_period_s"
META_OPERATOR = "operator"
META_OPERATOR_SUBJECT = "subject"
META_OPERATOR_FORCE_N = "force_N"
META_START = "start"
META_CONFIG = "config"
META_CONFIG_PROFILE = "profile"
META_CONFIG_SPOOL = "spool"
META_CONFIG_SPOOL_RADIUS_M = "radius_m"
META_SCENARIO = "scenario"
META_SCENARIO_NAME = "scenario_name"
META_SCENARIO_SUBJECT = "subject"
META_SCENARIO_MASS_KG = "mass_kg"
META_SCENARIO_SENSORS = "sensors"
META_SCENARIO_SCRIPT = "script"
META_SCENARIO_HAPTIC = "haptic"

SCHEMA_ENV = "GPT_RECORDING_SCHEMA"
SCHEMA_FILE = "recording_schema.json"


class SchemaError(ValueError):
    """A recording or schema file does not match what the tools need."""


def default_schema_path(script_path: Optional[str] = None) -> Optional[str]:
    """The schema file to check against: $GPT_RECORDING_SCHEMA, else
    <dir of the script>/../share/gptd/recording_schema.json, else None."""
    env = os.environ.get(SCHEMA_ENV)
    if env:
        if not os.path.isfile(env):
            raise SchemaError(f"{SCHEMA_ENV}={env}: no such file")
        return env
    script = script_path or (sys.argv[0] if sys.argv and sys.argv[0] else None)
    if script:
        here = os.path.dirname(os.path.realpath(script))
        cand = os.path.normpath(os.path.join(here, "..", "share", "gptd", SCHEMA_FILE))
        if os.path.isfile(cand):
            return cand
    return None


def installed_schema(script_path: Optional[str] = None) -> tuple[Optional[str], Optional[dict[str, Column]]]:
    """The schema file of default_schema_path and its columns, checked against
    every column these tools use; (None, None) when there is none. SchemaError
    names the file."""
    path = default_schema_path(script_path)
    if not path:
        return None, None
    schema = load_schema_file(path)
    problems = check_against_schema_file(schema)
    if problems:
        raise SchemaError(f"{path}: " + "; ".join(problems))
    return path, schema


def load_schema_file(path: str) -> dict[str, Column]:
    """Read recording_schema.json: a JSON list of {name, unit, description, sim_only}."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as e:
        raise SchemaError(f"{path}: cannot read: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise SchemaError(f"{path}:{e.lineno}:{e.colno}: not JSON: {e.msg}") from None
    if isinstance(data, dict) and "columns" in data:
        data = data["columns"]
    if not isinstance(data, list):
        raise SchemaError(f"{path}: expected a list of {{name, unit, description, sim_only}}")
    out: dict[str, Column] = {}
    for i, e in enumerate(data):
        if not isinstance(e, dict):
            raise SchemaError(f"{path}: entry [{i}]: expected an object")
        missing = [k for k in ("name", "unit", "sim_only") if k not in e]
        if missing:
            raise SchemaError(f"{path}: entry [{i}]: missing key(s) {', '.join(missing)}")
        out[str(e["name"])] = Column(str(e["name"]), str(e["unit"]), str(e.get("description", "")),
                                     bool(e["sim_only"]))
    return out


def _unit_key(u: str) -> str:
    # "N·m", "N.m", "Nm" and "N*m" are one unit; "-" and "" mean dimensionless.
    u = u.strip().replace("·", "").replace(".", "").replace("*", "").replace(" ", "")
    return "" if u in ("-", "—", "1") else u


def check_against_schema_file(schema: dict[str, Column], used: Iterable[Column] = ALL) -> list[str]:
    """Problems between the columns this module uses and a schema file's entries."""
    problems = []
    for c in used:
        s = schema.get(c.name)
        if s is None:
            problems.append(f"column '{c.name}' is used by the analysis but not in the schema file")
            continue
        if _unit_key(s.unit) != _unit_key(c.unit) and c.unit not in ("mask", "0/1", "") and s.unit not in (
                "mask", "0/1", ""):
            problems.append(f"column '{c.name}': unit '{s.unit}' in the schema file, '{c.unit}' here")
        if s.sim_only != c.sim_only:
            problems.append(f"column '{c.name}': sim_only {s.sim_only} in the schema file, {c.sim_only} here")
    return problems


def check_header(header: list[str], where: str, schema: Optional[dict[str, Column]] = None) -> None:
    """Raise SchemaError naming `where` if the header lacks a required column,
    repeats a name, or (with a schema file) holds a column the schema does not know."""
    seen = set()
    dup = [h for h in header if h in seen or seen.add(h)]
    if dup:
        raise SchemaError(f"{where}: repeated column(s) in the header: {', '.join(dup)}")
    missing = [c.name for c in REQUIRED if c.name not in header]
    if missing:
        raise SchemaError(f"{where}: missing column(s) {', '.join(missing)} (header: {','.join(header)})")
    if schema is not None:
        unknown = [h for h in header if h not in schema]
        if unknown:
            raise SchemaError(f"{where}: column(s) not in the recording schema: {', '.join(unknown)}")
