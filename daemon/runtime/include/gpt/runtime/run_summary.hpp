// gpt/runtime/run_summary.hpp — what happened in each trial of a gptd run,
// printed when the run ends, and the live counts the status panel shows.
//
// Fed with every TelemetrySample the recorder sees (RecorderMeta::on_sample,
// on the recorder thread), so a trial here is exactly a recorded trial: the
// rows of DIR/trial-NNNN.csv are the in-trial samples from the TrialBegin
// sample to the TrialEnd sample (docs/recording.md).
//
// Per trial (definitions in docs/recording.md, "End-of-run summary"):
//   steps resisted   maximal runs of rows in Resisting or Resisting Timer
//                    (Fig. 3.6, §3.3.4): one per resisted single-limb stance
//   mean force       measured cable force (true tension in simulation) over
//                    the rows from each step's force onset to its force
//                    termination, the Table 3.3 window of §3.5.1 (Fig. 3.9):
//                    onset = first row of the step whose force exceeds the
//                    residual level (4.5 N, Table 3.3 0 % BL); termination =
//                    first row after the step whose force is below it
//   onset delay      onset − the latest true unresisted toe-off at or before
//                    the step's first row (within 0.3 s)   (Table 3.2)
//   termination      termination − the latest true resisted toe-off at or
//   delay            before the step's end (within 0.3 s)  (Table 3.2)
//   faults seen      OR of the fault masks of the rows; commands rejected
//   files            the trial's CSV and YAML (from RecorderMeta::on_trial)
// The delays and the measured force need ground truth (GroundTruth::valid);
// without it the summary says so.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "gpt/runtime/telemetry.hpp"

namespace gpt::runtime {

struct RecorderMeta;

/// Mean, standard deviation and count of a set of values.
struct SummaryStat {
  double sum = 0.0, sum2 = 0.0;
  std::uint64_t n = 0;
  void add(double v) noexcept {
    sum += v;
    sum2 += v * v;
    ++n;
  }
  double mean() const noexcept;
  double sd() const noexcept;  ///< sample standard deviation (n − 1); NaN for n < 2
};

struct TrialSummary {
  unsigned number = 0;             ///< trial-NNNN number of the files (the daemon's count without --record)
  std::uint32_t daemon_trial = 0;  ///< trials started since the daemon started
  std::int32_t subject = 0;
  double start_t_s = 0.0, end_t_s = 0.0;
  std::uint64_t rows = 0;
  double force_set_N = 0.0;        ///< operator force at the trial's first row
  double force_set_min_N = 0.0, force_set_max_N = 0.0;  ///< differ when SetParam changed it
  int steps_resisted = 0;
  bool truth = false;              ///< every row had ground truth
  double residual_N = 4.5;         ///< onset/termination level used
  SummaryStat force_made_N;        ///< Table 3.3 window rows (truth only)
  SummaryStat force_step_mean_N;   ///< per step: the mean of its window rows
  SummaryStat force_asked_N;       ///< force_des_N over the rows in Resisting / Resisting Timer
  SummaryStat onset_delay_s, termination_delay_s;
  std::uint32_t faults_seen = 0;
  std::uint64_t commands_rejected = 0;
  std::string end_reason;          ///< trial_end_reason(): stop, calibration-done, force-limit, fault, end-of-run, shutdown, recorder-end
  std::string csv, yaml;           ///< files written ("" without --record)
  bool complete = false;           ///< the TrialEnd row was seen
};

class RunSummary {
 public:
  struct Options {
    double residual_N = 4.5;         ///< force onset/termination level (Table 3.3 0 % BL, Fig. 3.9)
    double toe_off_window_s = 0.3;   ///< a toe-off older than this is not the step's cause
  };
  RunSummary() : RunSummary(Options{}) {}
  explicit RunSummary(Options o) : opt_(o) {}

  /// Sets meta.on_sample to feed this summary and wraps meta.on_trial and
  /// meta.on_trial_failed (the previous callbacks are still called) to learn
  /// the files written and a recording failure. The summary must outlive the
  /// recorder.
  void attach(RecorderMeta& meta);

  /// Every sample, in order (the recorder's stream). Not for the control thread.
  void add(const TelemetrySample& s);
  /// A trial file was created (saved = false) or completed.
  void trial_file(bool saved, unsigned number, const std::string& csv_path);

  /// Trials so far (a copy; a running trial is included with complete = false).
  std::vector<TrialSummary> trials() const;

  /// What the status panel shows, readable from any thread.
  struct Live {
    std::uint32_t daemon_trial = 0;
    bool in_trial = false;
    double trial_start_t_s = 0.0;
    int steps_resisted = -1;        ///< of the running or last trial; -1 before the first
    std::string notice;             ///< last fault or rejection in words
    double notice_t_s = -1.0;
    bool notice_is_fault = false;
    std::string recording_error;    ///< the first recording failure ("" = none)
  };
  Live live() const;

  /// The end-of-run text (several lines, each ending in '\n').
  std::string text() const;

 private:
  void begin(const TelemetrySample& s);
  void row(const TelemetrySample& s);
  void end(const TelemetrySample& s);

  Options opt_;
  mutable std::mutex mu_;
  std::vector<TrialSummary> done_;
  bool open_ = false;
  TrialSummary cur_;
  // per-trial scan state
  TelemetrySample prev_{};
  bool have_prev_ = false;
  bool in_step_ = false;
  bool onset_found_ = false;      ///< this step's force rose above the residual
  bool window_open_ = false;      ///< accumulating Table 3.3 rows
  bool awaiting_termination_ = false;
  double termination_ref_s_ = -1.0;
  double last_true_to_r_s_ = -1e9, last_true_to_ur_s_ = -1e9;
  double step_onset_ref_s_ = -1.0;
  SummaryStat step_force_N_;      ///< the open window's rows
  void close_window();
  Live live_;
};

/// The text of RunSummary::text() for given trials (pure; unit tests).
std::string format_run_summary(const std::vector<TrialSummary>& trials);

}  // namespace gpt::runtime
