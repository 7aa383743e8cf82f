// The trial CSV schema, writer and reader; see gpt/recording/schema.hpp.
#include "gpt/recording/schema.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace gpt::recording {

namespace {

// State names (gpt::core::to_string(State)); the recording library does not
// depend on the core, so the numbering is repeated here and checked by a test.
constexpr const char* kStateNames[] = {"Idle",     "NonResisting", "Resisting", "ResistingTimer",
                                       "Reeling", "ManualReel",   "MotorError"};
constexpr int kStates = 7;

Column real(const char* n, const char* u, const char* d, double Row::*m, bool sim = false) {
  return Column{n, u, d, sim, ColumnKind::kReal, m, nullptr};
}
Column integer(const char* n, const char* u, const char* d, std::int64_t Row::*m, bool sim = false) {
  return Column{n, u, d, sim, ColumnKind::kInteger, nullptr, m};
}

const std::vector<Column> kColumns = {
    real("t_s", "s", "daemon time of the tick: tick x period since the loop's t0", &Row::t_s),
    Column{"state", "", "supervisor state after this tick, by name (Fig. 3.6)", false, ColumnKind::kState, nullptr,
           &Row::state},
    integer("r_stance", "0/1", "Ron: any resisted-side switch on (§3.3.4)", &Row::r_stance),
    integer("ur_stance", "0/1", "URon: any unresisted-side switch on", &Row::ur_stance),
    integer("switches", "mask", "12-bit switch mask the decision used (gpt/backend/frame.hpp)", &Row::switches),
    real("link_age_s", "s", "age of the newest foot-switch radio frame (1e9 before the first)", &Row::link_age_s),
    real("theta_rad", "rad", "shaft angle since Start (+ = cable unwound)", &Row::theta_rad),
    real("omega_rad_s", "rad/s", "estimated shaft speed", &Row::omega_rad_s),
    real("force_des_N", "N", "desired cable force after the ramp (0 when not resisting)", &Row::force_des_N),
    real("brake_cmd_A", "A", "brake coil current written to the devices (>= 0)", &Row::brake_cmd_A),
    real("motor_cmd_A", "A", "motor current written to the devices (+ unwinds, - reels in)", &Row::motor_cmd_A),
    integer("faults", "mask", "gpt::core::FaultBit mask", &Row::faults),
    real("load_cell_N", "N", "load cell (§2.2.2, validation only); empty without one", &Row::load_cell_N),
    real("sonar_m", "m", "sonar distance (§2.2.2); empty without one", &Row::sonar_m),
    integer("encoder_counts", "counts", "raw encoder counts (+ unwinding); empty without an encoder",
            &Row::encoder_counts),
    real("walking_angle_rad", "rad", "walking angle alpha in force (§3.7)", &Row::walking_angle_rad),
    integer("haptic", "", "force display: haptic element (0 free space, 1 constant, 2 spring, 3 damper); empty "
            "for the GPT", &Row::haptic),
    integer("dev_frames", "count", "good frames the device links received so far (all devices; 0 for the plant)",
            &Row::dev_frames),
    integer("dev_bad_frames", "count", "frames the device links rejected so far (checksum/CRC, length, malformed)",
            &Row::dev_bad_frames),
    integer("dev_gaps", "count", "frames missing by the senders' sequence numbers so far", &Row::dev_gaps),
    integer("dev_reconnects", "count", "times a device came back after a failure so far", &Row::dev_reconnects),
    integer("true_r_contact", "0/1", "resisted foot truly on the ground", &Row::true_r_contact, true),
    integer("true_ur_contact", "0/1", "unresisted foot truly on the ground", &Row::true_ur_contact, true),
    real("true_tension_N", "N", "cable tension at the harness", &Row::true_tension_N, true),
    real("true_pelvis_x_m", "m", "pelvis distance from the device", &Row::true_pelvis_x_m, true),
    real("true_pelvis_v_m_s", "m/s", "pelvis speed (+ away from the device)", &Row::true_pelvis_v_m_s, true),
    real("true_grf_r_N", "N", "resisted leg anterior-posterior ground reaction force (+ propulsion)",
         &Row::true_grf_r_N, true),
    real("true_grf_ur_N", "N", "unresisted leg AP ground reaction force", &Row::true_grf_ur_N, true),
    real("true_brake_torque_Nm", "N·m", "torque the brake applies to the shaft (signed, opposing motion)",
         &Row::true_brake_torque_Nm, true),
    real("true_motor_torque_Nm", "N·m", "torque the motor applies to the shaft (+ unwinds)",
         &Row::true_motor_torque_Nm, true),
};

std::string json_escape(const char* s) {
  std::string o;
  for (const char* p = s; *p; ++p) {
    if (*p == '"' || *p == '\\') o += '\\';
    o += *p;
  }
  return o;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = line.find(',', start);
    out.push_back(line.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start));
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  return out;
}

}  // namespace

const std::vector<Column>& columns() { return kColumns; }

std::string header(bool with_truth) {
  std::string h;
  for (const Column& c : kColumns) {
    if (c.sim_only && !with_truth) continue;
    if (!h.empty()) h += ',';
    h += c.name;
  }
  return h;
}

// [any thread]
std::size_t format_row(const Row& r, bool with_truth, char* buf, std::size_t cap) noexcept {
  std::size_t n = 0;
  bool first = true;
  for (const Column& c : kColumns) {
    if (c.sim_only && !with_truth) continue;
    if (!first) {
      if (n + 1 >= cap) return 0;
      buf[n++] = ',';
    }
    first = false;
    int w = 0;
    const std::size_t room = cap - n;
    switch (c.kind) {
      case ColumnKind::kReal: {
        const double v = r.*(c.real);
        w = std::isfinite(v) ? std::snprintf(buf + n, room, "%.6f", v) : 0;
        break;
      }
      case ColumnKind::kInteger: {
        const std::int64_t v = r.*(c.integer);
        w = v == kAbsent ? 0 : std::snprintf(buf + n, room, "%lld", static_cast<long long>(v));
        break;
      }
      case ColumnKind::kState: {
        const std::int64_t v = r.*(c.integer);
        w = std::snprintf(buf + n, room, "%s", (v >= 0 && v < kStates) ? kStateNames[v] : "Unknown");
        break;
      }
    }
    if (w < 0 || static_cast<std::size_t>(w) >= room) return 0;
    n += static_cast<std::size_t>(w);
  }
  if (n + 2 > cap) return 0;
  buf[n++] = '\n';
  buf[n] = '\0';
  return n;
}

std::string schema_json() {
  std::ostringstream o;
  o << "{\n  \"format\": \"" << kFormat << "\",\n  \"columns\": [\n";
  for (std::size_t i = 0; i < kColumns.size(); ++i) {
    const Column& c = kColumns[i];
    const char* kind = c.kind == ColumnKind::kReal ? "real" : c.kind == ColumnKind::kInteger ? "integer" : "state";
    o << "    {\"name\": \"" << c.name << "\", \"unit\": \"" << json_escape(c.unit) << "\", \"kind\": \"" << kind
      << "\", \"sim_only\": " << (c.sim_only ? "true" : "false") << ", \"description\": \""
      << json_escape(c.description) << "\"}" << (i + 1 < kColumns.size() ? "," : "") << "\n";
  }
  o << "  ],\n  \"states\": [";
  for (int i = 0; i < kStates; ++i) o << (i ? ", " : "") << "\"" << kStateNames[i] << "\"";
  o << "]\n}\n";
  return o.str();
}

Table read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  Table t;
  t.path = path;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty file (no header)");
  if (line == header(true)) {
    t.has_truth = true;
  } else if (line != header(false)) {
    throw std::runtime_error(path + ":1: header is not " + kFormat + " (expected '" + header(false) + "' or with " +
                             "the true_* columns)");
  }
  std::vector<const Column*> cols;
  for (const Column& c : kColumns)
    if (!c.sim_only || t.has_truth) cols.push_back(&c);
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    const auto fields = split(line);
    if (fields.size() != cols.size())
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + std::to_string(fields.size()) +
                               " fields, expected " + std::to_string(cols.size()));
    Row r;
    for (std::size_t i = 0; i < cols.size(); ++i) {
      const Column& c = *cols[i];
      const std::string_view f = fields[i];
      const auto bad = [&] {
        return std::runtime_error(path + ":" + std::to_string(lineno) + ": column " + c.name + ": cannot parse '" +
                                  std::string(f) + "'");
      };
      switch (c.kind) {
        case ColumnKind::kReal: {
          if (f.empty()) { r.*(c.real) = kNoValue; break; }
          double v = 0;
          const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
          if (res.ec != std::errc() || res.ptr != f.data() + f.size()) throw bad();
          r.*(c.real) = v;
          break;
        }
        case ColumnKind::kInteger: {
          if (f.empty()) { r.*(c.integer) = kAbsent; break; }
          long long v = 0;
          const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
          if (res.ec != std::errc() || res.ptr != f.data() + f.size()) throw bad();
          r.*(c.integer) = v;
          break;
        }
        case ColumnKind::kState: {
          int found = -1;
          for (int s = 0; s < kStates; ++s)
            if (f == kStateNames[s]) found = s;
          if (found < 0) throw bad();
          r.*(c.integer) = found;
          break;
        }
      }
    }
    t.rows.push_back(r);
  }
  return t;
}

}  // namespace gpt::recording
