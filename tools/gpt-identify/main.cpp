// gpt-identify-run — one adaptive identification run (§2.3.2, eqs.
// 2.3.3–2.3.6) against the virtual plant's shaft, written as CSV. The
// researcher's tool is gpt-identify (Python), which runs this for the motor
// alone and the motor with its coupler, summarises and plots (Fig. 2.5).
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "gpt/config/config.hpp"
#include "gpt/yamlcheck/reader.hpp"
#include "ident_run.hpp"

namespace {
constexpr int kExitOk = 0;
constexpr int kExitBadInput = 2;
constexpr int kExitFailed = 3;
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "gpt-identify-run — adaptive identification of the shaft's inertia J and damping b (thesis §2.3.2, eqs. "
      "2.3.3-2.3.6: theta_des = 25 sin t + 25 sin sqrt(2) t) against the virtual plant; one CSV row per "
      "control tick. gpt-identify runs it for both shafts of Fig. 2.5 and plots."};
  std::string plant = "motor";
  std::string config_path;
  std::string csv_path;
  gpt::identify::RunOptions o;
  double kt = o.kt_command_Nm_A;
  app.add_option("--plant", plant,
                 "motor: the motor alone (Fig. 2.5a, J 5.60e-5 kg m^2, b 7.45e-5 N m s); motor_coupler: with the "
                 "shaft coupler (Fig. 2.5b, J 5.98e-5, b 7.50e-5); tau_f 0.021 N m for both")
      ->check(CLI::IsMember({"motor", "motor_coupler"}));
  app.add_option("--config", config_path,
                 "daemon configuration whose ident: section (gains, initial estimates, amplitude) is used "
                 "(default: the embedded defaults, as config/force-display.yaml)");
  app.add_option("--duration-s", o.duration_s, "seconds of identification (default 400)")
      ->check(CLI::Range(0.01, 1e5));
  app.add_option("--rate-Hz", o.rate_Hz, "controller rate (default 100, as §2.3.2)")->check(CLI::Range(10.0, 10000.0));
  app.add_option("--kt-Nm-A", kt,
                 "torque constant used for the current command and by the plant (default 0.076, §2.3.2)")
      ->check(CLI::Range(0.001, 10.0));
  std::string velocity = "tachometer";
  app.add_option("--velocity", velocity,
                 "tachometer: the shaft's speed at each tick (default); encoder: the difference of successive "
                 "encoder readings (lags half a period: b comes out ~30 % high at 100 Hz)")
      ->check(CLI::IsMember({"tachometer", "encoder"}));
  app.add_option("--csv", csv_path, "write the CSV here ('-' = standard output)")->required();
  CLI11_PARSE(app, argc, argv);
  o.kt_command_Nm_A = kt;
  o.kt_true_Nm_A = kt;
  o.velocity = velocity == "encoder" ? gpt::identify::VelocitySource::kEncoderDifference
                                     : gpt::identify::VelocitySource::kTachometer;

  gpt::core::IdentParams ip = gpt::config::defaults().params.ident;
  if (!config_path.empty()) {
    try {
      ip = gpt::config::load_file(config_path).params.ident;
    } catch (const gpt::yamlcheck::LoadError& e) {
      std::fprintf(stderr, "gpt-identify-run: %s\n", e.what());
      return kExitBadInput;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "gpt-identify-run: %s: %s\n", config_path.c_str(), e.what());
      return kExitBadInput;
    }
  }
  const gpt::identify::ShaftTruth shaft =
      plant == "motor" ? gpt::identify::motor_alone() : gpt::identify::motor_with_coupler();

  // Write to a temporary name and rename at the end: no half-written CSV.
  const bool to_stdout = csv_path == "-";
  const std::string tmp = to_stdout ? std::string() : csv_path + ".part";
  std::FILE* f = to_stdout ? stdout : std::fopen(tmp.c_str(), "w");
  if (f == nullptr) {
    std::fprintf(stderr, "gpt-identify-run: %s: cannot write: %s\n", tmp.c_str(), std::strerror(errno));
    return kExitBadInput;
  }
  std::fprintf(f, "# gpt-identify-run plant=%s J_true_kgm2=%.6g b_true_Nms=%.6g friction_Nm=%.6g rate_Hz=%g kt_Nm_A=%g velocity=%s\n",
               shaft.name.c_str(), shaft.J_kgm2, shaft.b_Nms, shaft.friction_Nm, o.rate_Hz, kt, velocity.c_str());
  std::fprintf(f, "t_s,theta_des_rad,theta_rad,error_rad,omega_rad_s,torque_Nm,J_hat_kgm2,b_hat_Nms\n");
  try {
    gpt::identify::run(ip, shaft, o, [f](const gpt::identify::Sample& s) {
      std::fprintf(f, "%.4f,%.6f,%.6f,%.6f,%.5f,%.7g,%.7g,%.7g\n", s.t_s, s.theta_des_rad, s.theta_rad, s.error_rad,
                   s.omega_rad_s, s.torque_Nm, s.J_hat_kgm2, s.b_hat_Nms);
    });
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gpt-identify-run: %s\n", e.what());
    if (!to_stdout) {
      std::fclose(f);
      std::remove(tmp.c_str());
    }
    return kExitFailed;
  }
  if (!to_stdout) {
    if (std::fclose(f) != 0 || std::rename(tmp.c_str(), csv_path.c_str()) != 0) {
      std::fprintf(stderr, "gpt-identify-run: %s: %s\n", csv_path.c_str(), std::strerror(errno));
      std::remove(tmp.c_str());
      return kExitFailed;
    }
  } else {
    std::fflush(stdout);
  }
  return kExitOk;
}
