// gpt/runtime/recorder.hpp — the recorder/logger thread.
//
// Consumes every TelemetrySample of the recorder ring (DESIGN §3) and
//   * writes one trial per Start → back-in-Idle (§3.3.4: "after the operator
//     clicks Stop ... all data collected during the walking trial ... are
//     saved"): DIR/trial-NNNN.csv (a row per tick) and DIR/trial-NNNN.yaml
//     (metadata; written at Start with `status: recording`, atomically
//     replaced at the end with `status: complete`, or `status: failed` with
//     the reason and the rows that reached the file when any write, flush,
//     sync or close of the trial failed), NNNN continuing after the highest
//     number already in DIR; a trial counts as saved only once both files
//     are fsync'ed (file and directory);
//   * flushes the CSV at least every flush_interval_s of wall time so a
//     kill -9 loses at most the last ~100 ms;
//   * at construction checks that DIR exists (or can be created), is
//     writable and has room for min_free_s of recording;
//   * logs operator events (accepted/rejected commands, faults, trials) from
//     this non-real-time thread; state changes at debug level.
// Column list and formats: docs/recording.md. Not for the control thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "gpt/recording/schema.hpp"
#include "gpt/runtime/telemetry.hpp"

namespace gpt::runtime {

struct RecorderMeta {
  std::string dir;                 ///< "" = do not record (events are still logged)
  bool fast = false;               ///< virtual time: no wall-clock values in files; 0.5 ms naps on an empty ring (2 ms otherwise)
  bool sim = false;                ///< write the ground-truth columns
  double period_s = 1e-3;
  std::string software_version;
  std::string backend;
  std::string config_source, config_digest, config_yaml;
  std::string scenario_source, scenario_name, scenario_yaml;  ///< empty without a scenario
  std::uint64_t seed = 0;
  double flush_interval_s = 0.02;  ///< wall time between write(2) calls
  /// Seconds of recording (at the control rate) the directory's free space
  /// must hold at start-up; 0 = no free-space check.
  double min_free_s = 600.0;
  /// Called on the recorder thread when a trial file is created (saved=false)
  /// and when both files are complete and durable (saved=true; never for a
  /// trial whose recording failed).
  std::function<void(bool saved, std::uint32_t trial, const std::string& file, double t_s)> on_trial;
  /// Called on the recorder thread with every sample, before it is recorded.
  std::function<void(const TelemetrySample&)> on_sample;
  /// Called on the recorder thread the moment a trial's recording fails
  /// (once per trial): `reason` names the file, the operation and errno.
  std::function<void(std::uint32_t trial, const std::string& file, const std::string& reason, double t_s)>
      on_trial_failed;
};

/// Bytes per CSV row assumed by the start-up free-space check (docs/recording.md).
std::size_t row_bytes_estimate(bool sim) noexcept;

/// CSV header (without the truth columns unless `sim`), no trailing newline
/// (gpt/recording/schema.hpp).
std::string csv_header(bool sim);
/// A sample as a row of the trial CSV. [any thread] no allocation.
recording::Row to_row(const TelemetrySample& s) noexcept;
/// Format one CSV row (with '\n') into buf; returns its length (< len), 0
/// if it does not fit. [any thread] no allocation.
int format_csv_row(const TelemetrySample& s, bool sim, char* buf, int len) noexcept;
/// Highest NNNN of DIR/trial-NNNN.{csv,yaml}; 0 when none.
unsigned highest_trial_number(const std::string& dir);

class Recorder {
 public:
  /// Throws std::runtime_error (setup time) if dir cannot be created, is not
  /// writable or lacks room for meta.min_free_s of recording. Removes
  /// trial-NNNN.yaml.tmp left by a process that was killed.
  Recorder(TelemetryRing& ring, RecorderMeta meta);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Thread body: consume until `producer_done` is set and the ring is empty.
  void run(const std::atomic<bool>& producer_done);

  // Results (read after run() returned).
  std::uint64_t samples_seen() const noexcept { return samples_; }
  unsigned trials_completed() const noexcept { return trials_completed_; }  ///< saved
  unsigned trials_failed() const noexcept { return trials_failed_; }
  /// The first recording error ("" = none).
  const std::string& error() const noexcept { return error_; }
  const TelemetrySample& last_sample() const noexcept { return last_; }

 private:
  struct Trial;
  void consume(const TelemetrySample& s);
  void log_events(const TelemetrySample& s);
  void begin_trial(const TelemetrySample& s);
  void end_trial(const TelemetrySample& s);
  void fail_trial(const std::string& reason, double t_s);
  std::string trial_yaml(const char* status, const char* end_reason) const;

  TelemetryRing& ring_;
  RecorderMeta meta_;
  Trial* trial_ = nullptr;
  unsigned next_number_ = 1;
  std::uint64_t samples_ = 0;
  unsigned trials_completed_ = 0, trials_failed_ = 0;
  std::string error_;
  TelemetrySample last_{};
  core::State last_state_ = core::State::kIdle;
  std::uint32_t last_faults_ = 0;
};

}  // namespace gpt::runtime
