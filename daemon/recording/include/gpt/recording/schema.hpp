// gpt/recording/schema.hpp — the trial CSV, written once: its columns (name,
// unit, meaning, whether only a simulation has it), the row they hold, the
// writer and the reader. The daemon's recorder, gpt-record, the tests and the
// analysis tools (through recording_schema.json, written from this table)
// all use it; docs/recording.md describes the same columns.
//
// Format: a header row, then one row per control tick, comma-separated, no
// quoting, '\n' line ends, fixed formats (%.6f for every real, integers in
// decimal, the state by name) so identical runs are byte-identical. A sensor
// the device lacks (NaN real, kAbsent integer) is an empty field.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace gpt::recording {

inline constexpr const char* kFormat = "gptd-trial/1";
inline constexpr std::int64_t kAbsent = std::numeric_limits<std::int64_t>::min();
inline constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();

/// One tick of a trial. Reals in SI units, named with their unit.
struct Row {
  double t_s = 0.0;
  std::int64_t state = 0;          ///< gpt::core::State number (written by name)
  std::int64_t r_stance = 0;
  std::int64_t ur_stance = 0;
  std::int64_t switches = 0;
  double link_age_s = 0.0;
  double theta_rad = 0.0;
  double omega_rad_s = 0.0;
  double force_des_N = 0.0;
  double brake_cmd_A = 0.0;
  double motor_cmd_A = 0.0;
  std::int64_t faults = 0;
  double load_cell_N = kNoValue;
  double sonar_m = kNoValue;
  std::int64_t encoder_counts = kAbsent;
  double walking_angle_rad = 0.0;
  std::int64_t haptic = kAbsent;
  std::int64_t dev_frames = 0;
  std::int64_t dev_bad_frames = 0;
  std::int64_t dev_gaps = 0;
  std::int64_t dev_reconnects = 0;
  // Simulation side channel (truth columns, present only in simulated recordings).
  std::int64_t true_r_contact = 0;
  std::int64_t true_ur_contact = 0;
  double true_tension_N = 0.0;
  double true_pelvis_x_m = 0.0;
  double true_pelvis_v_m_s = 0.0;
  double true_grf_r_N = 0.0;
  double true_grf_ur_N = 0.0;
  double true_brake_torque_Nm = 0.0;
  double true_motor_torque_Nm = 0.0;
};

enum class ColumnKind : std::uint8_t { kReal = 0, kInteger = 1, kState = 2 };

struct Column {
  const char* name;
  const char* unit;
  const char* description;
  bool sim_only;       ///< a truth column: written only in simulation
  ColumnKind kind;
  double Row::*real;        ///< kReal
  std::int64_t Row::*integer;  ///< kInteger, kState
};

/// Every column, in file order.
const std::vector<Column>& columns();
/// The header line (no '\n'), with or without the truth columns.
std::string header(bool with_truth);
/// [any thread, no allocation] One row with '\n' into buf; returns its length,
/// or 0 when it does not fit (a row never exceeds kMaxRowBytes).
inline constexpr std::size_t kMaxRowBytes = 1024;
std::size_t format_row(const Row& r, bool with_truth, char* buf, std::size_t cap) noexcept;
/// The schema as JSON (format, then the columns with name, unit, kind,
/// description, sim_only), for tools in other languages.
std::string schema_json();

/// A trial CSV read back.
struct Table {
  std::string path;
  bool has_truth = false;
  std::vector<Row> rows;
};
/// Throws std::runtime_error naming the file and line: a header that is not
/// this schema's (missing, unknown or reordered columns), a row with the
/// wrong number of fields, a field that does not parse.
Table read_csv(const std::string& path);

}  // namespace gpt::recording
