// phm_plant_sweep: the W_f study of docs/plant-model.md. For each fault model, runs the §4 test
// for W_f = 0 .. max in steps, on the same seeds (common random numbers), and prints the features
// of the monitored actuator computed locally from the acquired window:
//   f1 = mean RMS_i, f2 = mean |dRMS|, f3 = max dRMS - min dRMS (Eq. 14-16),
//   fv = std_i( RMS(i_i - ihat_i) / (RMS(V_i) + V_off) ) (Eq. 28, V_off = 1 V),
// plus the truth: faulted-phase RMS and the shorted-loop current. Usage:
//   phm_plant_sweep [--params F] [--seeds N] [--first-seed S] [--inverter averaged|switching]
//                   [--model eq5|interturn|both] [--max 0.7] [--step 0.05] [--phase 0|1|2]
//                   [--cosim] [--csv FILE] [--verbose] [--rtol R] [--reinit] [--cvode]
//                   [--integrator auto|erk|cvode|mri|imex] [--imex-order 3|4|5] [--imex-full-jacobian]
//                   [--fixed-erk N]
//   phm_plant_sweep --compare [--integrator ...] [--rtol ...] [...]: a variant vs the default (features, RMS)
//   phm_plant_sweep --qss-check [--seeds N] [--inverter ...]: quasi-steady fault loop vs full model
//   phm_plant_sweep --validate [--max W_f] [--seeds N] [--model ...]: co-sim vs monolithic, tolerance
//   refinement, energy residual and switching-vs-averaged RMS differences per seed.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <string>
#include <vector>

#include "phm/feature/features.hpp"
#include "phm/plant_sim/plant_sim.hpp"

namespace {

using namespace phm::plant;

struct Features {
  double f1 = 0, f2 = 0, f3 = 0, fv = 0;
};

constexpr const char* kFeatureSource = "phm_feature_core (compute_features, default FeatureOptions)";
Features features(const AcquisitionWindow& w) {
  const phm::feature::WindowView v = phm::feature::make_view(w, "monitored");
  const phm::feature::Features r = phm::feature::compute_features(v, phm::feature::FeatureOptions{});
  return Features{r.f1, r.f2, r.f3, std::isnan(r.fv) ? 0.0 : r.fv};
}

// --validate: the figures quoted in docs/plant-model.md for seeds first..first+n-1.
int validate(const PlantParams& params, std::uint64_t first_seed, int seeds, double wf, FaultModel fm) {
  std::printf("# validation, W_f %.2f on phase a, %s model\n", wf, fm == FaultModel::kPaperEq5 ? "eq5" : "interturn");
  std::printf("%5s %9s %9s %11s %11s %11s %11s %9s %9s\n", "seed", "f1_mono", "f1_cosim", "cosim_dRMS%", "tol_dRMS%",
              "energy_res%", "sw_dRMS%", "wall_av", "wall_co");
  for (int s = 0; s < seeds; ++s) {
    HealthState mon;
    mon.fault_ratio[0] = wf;
    TestOptions o;
    o.seed = first_seed + static_cast<std::uint64_t>(s);
    o.fault_model = fm;
    o.energy_audit = true;
    const PairTestResult mono = run_pair_test(params, mon, HealthState{}, o);
    o.energy_audit = false;
    o.execution = ExecutionMode::kCoSimulation;
    const PairTestResult co = run_pair_test(params, mon, HealthState{}, o);
    o.execution = ExecutionMode::kMonolithic;
    o.solver.rtol *= 0.5;
    o.solver.atol_scale *= 0.5;
    const PairTestResult fine = run_pair_test(params, mon, HealthState{}, o);
    o.solver = SolverOptions{};
    o.inverter = InverterLevel::kSwitching;
    PlantParams short_p = params;  // switching level on a 0.2 s test (cost)
    short_p.test.duration_s = 0.2;
    short_p.test.acquisition_start_s = 0.1;
    short_p.test.force_ramp_time_s = 0.05;
    const PairTestResult sw = run_pair_test(short_p, mon, HealthState{}, o);
    o.inverter = InverterLevel::kAveraged;
    const PairTestResult av = run_pair_test(short_p, mon, HealthState{}, o);
    double d_co = 0, d_tol = 0, d_sw = 0;
    for (std::size_t j = 0; j < 3; ++j) {
      for (const auto* pr : {&mono.monitored_truth, &mono.opposing_truth}) (void)pr;
      d_co = std::max(
          {d_co, std::abs(co.monitored_truth.phase_current_rms_a[j] / mono.monitored_truth.phase_current_rms_a[j] - 1),
           std::abs(co.opposing_truth.phase_current_rms_a[j] / mono.opposing_truth.phase_current_rms_a[j] - 1)});
      d_tol = std::max(
          {d_tol,
           std::abs(fine.monitored_truth.phase_current_rms_a[j] / mono.monitored_truth.phase_current_rms_a[j] - 1),
           std::abs(fine.opposing_truth.phase_current_rms_a[j] / mono.opposing_truth.phase_current_rms_a[j] - 1)});
      d_sw = std::max(d_sw,
                      std::abs(sw.monitored_truth.phase_current_rms_a[j] / av.monitored_truth.phase_current_rms_a[j] -
                               1));
    }
    std::printf("%5llu %9.4f %9.4f %11.5f %11.5f %11.5f %11.4f %9.3f %9.3f\n", static_cast<unsigned long long>(o.seed),
                features(mono.monitored).f1, features(co.monitored).f1, 100 * d_co, 100 * d_tol,
                100 * mono.energy->residual_relative(), 100 * d_sw, mono.wall_time_s, co.wall_time_s);
  }
  return 0;
}

// --qss-check: error of the quasi-steady fault-loop reduction against the full model (same ERK,
// same tolerances, same seed), per W_f, and the CPU cost of each (quoted in docs/plant-model.md).
int qss_check(const PlantParams& params, std::uint64_t first_seed, int seeds, InverterLevel inverter) {
  std::printf("# quasi-steady fault loop vs full model (ERK both), %s level, %d seed(s) from %llu\n",
              inverter == InverterLevel::kAveraged ? "averaged" : "switching", seeds,
              static_cast<unsigned long long>(first_seed));
  std::printf("%8s %5s %10s %10s %10s %10s %10s %10s %10s %9s %9s\n", "W_f", "seed", "tau_f[us]", "dPhRMS%", "dIfRMS%",
              "df1%", "df2[mA]", "df3[mA]", "f2[mA]", "wall_qss", "wall_full");
  for (double wf : {1e-4, 1e-3, 1e-2, 0.05}) {
    for (int s = 0; s < seeds; ++s) {
      HealthState mon;
      mon.fault_ratio[0] = wf;
      TestOptions o;
      o.seed = first_seed + static_cast<std::uint64_t>(s);
      o.inverter = inverter;
      o.solver.quasi_steady_fault_loop_below_s = 1.0;  // force the reduction at every W_f
      const PairTestResult q = run_pair_test(params, mon, HealthState{}, o);
      o.solver.averaged = AveragedIntegrator::kArkodeErk;  // full model
      const PairTestResult f = run_pair_test(params, mon, HealthState{}, o);
      double d_ph = 0;
      for (std::size_t j = 0; j < 3; ++j)
        d_ph = std::max(d_ph,
                        std::abs(q.monitored_truth.phase_current_rms_a[j] / f.monitored_truth.phase_current_rms_a[j] -
                                 1));
      const Features fq = features(q.monitored), ff = features(f.monitored);
      const PlantParams& p = params;
      const double lm = -2.0 * p.motor.mutual_inductance_h, lls = p.motor.self_inductance_h - lm;
      const double tau = (wf * wf * lm + wf * lls) /
                         (wf * p.motor.phase_resistance_ohm + p.fault.inter_turn_resistance_ohm);
      std::printf("%8.0e %5llu %10.3f %10.5f %10.4f %10.5f %10.4f %10.4f %10.3f %9.3f %9.3f\n", wf,
                  static_cast<unsigned long long>(o.seed), 1e6 * tau, 100 * d_ph,
                  100 * (q.monitored_truth.fault_current_rms_a / f.monitored_truth.fault_current_rms_a - 1),
                  100 * (fq.f1 / ff.f1 - 1), 1e3 * (fq.f2 - ff.f2), 1e3 * (fq.f3 - ff.f3), 1e3 * ff.f2, q.wall_time_s,
                  f.wall_time_s);
      std::fflush(stdout);
    }
  }
  return 0;
}

// --compare: an averaged-level integrator variant against the default (kAuto), same seeds and
// W_f (docs/plant-model.md, "Implicit and IMEX integrators"). Per case: the largest relative
// change of the acquired phase RMS (3 phases, monitored actuator) and of the noise-free phase RMS
// (both actuators), the change of f1 (relative), f2 and f3 (mA and relative to f1), fv
// (relative), and the CPU time of each run.
double acquired_rms(const std::vector<float>& v) {
  double s = 0;
  for (float x : v) s += static_cast<double>(x) * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}
int compare(const PlantParams& params, std::uint64_t first_seed, int seeds, double wf_max, double wf_step,
            const std::vector<FaultModel>& models, const SolverOptions& variant, bool ziggurat) {
  std::printf("# variant vs default kAuto; max over phases of |relative change|\n");
  std::printf("%9s %5s %5s %10s %10s %10s %9s %9s %10s %10s %9s %9s\n", "model", "W_f", "seed", "dRMSacq%", "dRMStrue%",
              "df1%", "df2[mA]", "df3[mA]", "df23/f1%", "dfv%", "cpu_def", "cpu_var");
  double worst_acq = 0, worst_true = 0, worst_f1 = 0, worst_f23 = 0, worst_fv = 0, cpu_d = 0, cpu_v = 0;
  const int n_wf = static_cast<int>(std::floor(wf_max / wf_step + 1e-9)) + 1;
  for (FaultModel fm : models) {
    for (int w = 0; w < n_wf; ++w) {
      for (int s = 0; s < seeds; ++s) {
        HealthState mon;
        mon.fault_ratio[0] = w * wf_step;
        TestOptions o;
        o.seed = first_seed + static_cast<std::uint64_t>(s);
        o.fault_model = fm;
        auto cpu = [] { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; };
        double c0 = cpu();
        const PairTestResult d = run_pair_test(params, mon, HealthState{}, o);
        const double cd = cpu() - c0;
        o.solver = variant;
        if (ziggurat) o.noise = NormalMethod::kZiggurat;
        c0 = cpu();
        const PairTestResult v = run_pair_test(params, mon, HealthState{}, o);
        const double cv = cpu() - c0;
        cpu_d += cd;
        cpu_v += cv;
        double d_acq = 0, d_true = 0;
        const std::vector<float>* pd[3] = {&d.monitored.i_a, &d.monitored.i_b, &d.monitored.i_c};
        const std::vector<float>* pv[3] = {&v.monitored.i_a, &v.monitored.i_b, &v.monitored.i_c};
        for (std::size_t j = 0; j < 3; ++j) {
          d_acq = std::max(d_acq, std::abs(acquired_rms(*pv[j]) / acquired_rms(*pd[j]) - 1));
          d_true = std::max(
              {d_true,
               std::abs(v.monitored_truth.phase_current_rms_a[j] / d.monitored_truth.phase_current_rms_a[j] - 1),
               std::abs(v.opposing_truth.phase_current_rms_a[j] / d.opposing_truth.phase_current_rms_a[j] - 1)});
        }
        const Features fd = features(d.monitored), fv = features(v.monitored);
        const double df1 = fv.f1 / fd.f1 - 1;
        const double df23 = std::max(std::abs(fv.f2 - fd.f2), std::abs(fv.f3 - fd.f3)) / fd.f1;
        const double dfv = fd.fv > 0 ? fv.fv / fd.fv - 1 : 0.0;
        worst_acq = std::max(worst_acq, d_acq);
        worst_true = std::max(worst_true, d_true);
        worst_f1 = std::max(worst_f1, std::abs(df1));
        worst_f23 = std::max(worst_f23, df23);
        worst_fv = std::max(worst_fv, std::abs(dfv));
        std::printf("%9s %5.2f %5llu %10.5f %10.5f %10.5f %9.3f %9.3f %10.5f %10.3f %9.3f %9.3f\n",
                    fm == FaultModel::kPaperEq5 ? "eq5" : "interturn", mon.fault_ratio[0],
                    static_cast<unsigned long long>(o.seed), 100 * d_acq, 100 * d_true, 100 * df1,
                    1e3 * (fv.f2 - fd.f2), 1e3 * (fv.f3 - fd.f3), 100 * df23, 100 * dfv, cd, cv);
        std::fflush(stdout);
      }
    }
  }
  std::printf(
      "# worst: acquired RMS %.5f %%, true RMS %.5f %%, f1 %.5f %%, f2/f3 %.5f %% of f1, fv %.3f %%; "
      "CPU variant / default %.2f\n",
      100 * worst_acq, 100 * worst_true, 100 * worst_f1, 100 * worst_f23, 100 * worst_fv, cpu_v / cpu_d);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string params_path, model = "both", csv;
    int seeds = 3, phase = 0;
    std::uint64_t first_seed = 1;
    double wf_max = 0.7, wf_step = 0.05;
    InverterLevel inverter = InverterLevel::kAveraged;
    bool cosim = false, verbose = false, reinit = false, do_validate = false, use_cvode = false, do_qss = false;
    AveragedIntegrator integrator = AveragedIntegrator::kAuto;
    int imex_order = SolverOptions{}.imex_order, fixed_erk = 0;
    int exp_order = SolverOptions{}.exp_rk_order, exp_steps = SolverOptions{}.exp_rk_steps_per_macro_step;
    int exp_window_steps = SolverOptions{}.exp_rk_window_steps_per_macro_step;
    bool ziggurat = false;
    bool imex_full = false, do_compare = false;
    double rtol = SolverOptions{}.rtol;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto next = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument("missing value after " + a);
        return argv[++i];
      };
      if (a == "--params")
        params_path = next();
      else if (a == "--seeds")
        seeds = std::stoi(next());
      else if (a == "--first-seed")
        first_seed = std::stoull(next());
      else if (a == "--model")
        model = next();
      else if (a == "--max")
        wf_max = std::stod(next());
      else if (a == "--step")
        wf_step = std::stod(next());
      else if (a == "--phase")
        phase = std::stoi(next());
      else if (a == "--csv")
        csv = next();
      else if (a == "--cosim")
        cosim = true;
      else if (a == "--verbose")
        verbose = true;
      else if (a == "--validate")
        do_validate = true;
      else if (a == "--qss-check")
        do_qss = true;
      else if (a == "--reinit")
        reinit = true;
      else if (a == "--cvode")
        use_cvode = true;
      else if (a == "--rtol")
        rtol = std::stod(next());
      else if (a == "--imex-order")
        imex_order = std::stoi(next());
      else if (a == "--fixed-erk")
        fixed_erk = std::stoi(next());
      else if (a == "--exp-order")
        exp_order = std::stoi(next());
      else if (a == "--exp-steps")
        exp_steps = std::stoi(next());
      else if (a == "--exp-window-steps")
        exp_window_steps = std::stoi(next());
      else if (a == "--ziggurat")
        ziggurat = true;
      else if (a == "--imex-full-jacobian")
        imex_full = true;
      else if (a == "--compare")
        do_compare = true;
      else if (a == "--integrator") {
        const std::string v = next();
        if (v == "auto")
          integrator = AveragedIntegrator::kAuto;
        else if (v == "erk")
          integrator = AveragedIntegrator::kArkodeErk;
        else if (v == "cvode")
          integrator = AveragedIntegrator::kCvodeBdf;
        else if (v == "mri")
          integrator = AveragedIntegrator::kExponentialMri;
        else if (v == "imex")
          integrator = AveragedIntegrator::kArkImex;
        else if (v == "exprk")
          integrator = AveragedIntegrator::kExponentialRk;
        else
          throw std::invalid_argument("--integrator auto|erk|cvode|mri|imex|exprk");
      } else if (a == "--inverter") {
        const std::string v = next();
        if (v == "averaged")
          inverter = InverterLevel::kAveraged;
        else if (v == "switching")
          inverter = InverterLevel::kSwitching;
        else
          throw std::invalid_argument("--inverter averaged|switching");
      } else
        throw std::invalid_argument("unknown option " + a);
    }
    if (phase < 0 || phase > 2) throw std::invalid_argument("--phase 0|1|2");
    PlantParams params = default_params();
    if (!params_path.empty()) {
      const auto loaded = load_params(params_path);
      if (!loaded) throw std::invalid_argument(loaded.error);
      params = *loaded;
    }
    std::vector<FaultModel> models;
    if (model == "eq5" || model == "both") models.push_back(FaultModel::kPaperEq5);
    if (model == "interturn" || model == "both") models.push_back(FaultModel::kInterTurn);
    if (models.empty()) throw std::invalid_argument("--model eq5|interturn|both");
    if (do_qss) return qss_check(params, first_seed, seeds, inverter);
    if (do_compare) {
      SolverOptions v;
      v.averaged = use_cvode ? AveragedIntegrator::kCvodeBdf : integrator;
      v.rtol = rtol;
      v.reinit_each_macro_step = reinit;
      v.imex_order = imex_order;
      v.imex_actuator_jacobian = imex_full;
      v.erk_fixed_steps_per_macro_step = fixed_erk;
      v.exp_rk_order = exp_order;
      v.exp_rk_steps_per_macro_step = exp_steps;
      v.exp_rk_window_steps_per_macro_step = exp_window_steps;
      return compare(params, first_seed, seeds, wf_max, wf_step, models, v, ziggurat);
    }
    if (do_validate) {
      for (FaultModel fm : models) validate(params, first_seed, seeds, wf_max, fm);
      return 0;
    }
    FILE* out = csv.empty() ? nullptr : std::fopen(csv.c_str(), "w");
    if (!csv.empty() && !out) throw std::runtime_error(csv + ": cannot open");
    if (out) std::fprintf(out, "model,wf,seed,f1,f2,f3,fv,faulted_rms_true,fault_loop_rms,wall_s\n");
    const int n_wf = static_cast<int>(std::floor(wf_max / wf_step + 1e-9)) + 1;
    for (FaultModel fm : models) {
      const char* name = fm == FaultModel::kPaperEq5 ? "eq5" : "interturn";
      std::printf("# features: %s\n", kFeatureSource);
      std::printf("# fault model %s, inverter %s, %d seed(s) from %llu, faulted phase %d\n", name,
                  inverter == InverterLevel::kAveraged ? "averaged" : "switching", seeds,
                  static_cast<unsigned long long>(first_seed), phase);
      std::printf("%6s %9s %9s %9s %9s %11s %11s %8s\n", "W_f", "f1[A]", "f2[A]", "f3[A]", "fv", "i_ph,true", "i_f,rms",
                  "wall[s]");
      std::vector<Features> mean(static_cast<std::size_t>(n_wf));
      for (int w = 0; w < n_wf; ++w) {
        const double wf = w * wf_step;
        Features acc;
        double ph = 0, ifr = 0, wall = 0;
        for (int s = 0; s < seeds; ++s) {
          HealthState mon;
          mon.fault_ratio[static_cast<std::size_t>(phase)] = wf;
          TestOptions o;
          o.seed = first_seed + static_cast<std::uint64_t>(s);
          o.inverter = inverter;
          o.fault_model = fm;
          o.solver.rtol = rtol;
          o.solver.reinit_each_macro_step = reinit;
          o.solver.averaged = use_cvode ? AveragedIntegrator::kCvodeBdf : integrator;
          o.solver.imex_order = imex_order;
          o.solver.imex_actuator_jacobian = imex_full;
          o.solver.erk_fixed_steps_per_macro_step = fixed_erk;
          o.execution = cosim ? ExecutionMode::kCoSimulation : ExecutionMode::kMonolithic;
          const PairTestResult r = run_pair_test(params, mon, HealthState{}, o);
          const Features f = features(r.monitored);
          if (verbose)
            std::printf(
                "#  seed %llu: ambient %.1f C, load %.0f N at %.4f s; mon force %.0f N speed %.1f rad/s "
                "pos err %.2e m; opp force %.0f N; steps %ld rhs %ld restarts %ld err-fails %ld jac %ld "
                "lsetups %ld; wall %.3f s\n",
                static_cast<unsigned long long>(o.seed), r.ambient_temp_c, r.load.force_n, r.load.time_s,
                r.monitored_truth.mean_rod_force_n, r.monitored_truth.mean_motor_speed_rad_s,
                r.monitored_truth.rms_position_error_m, r.opposing_truth.mean_rod_force_n, r.stats.steps,
                r.stats.rhs_evals, r.stats.restarts, r.stats.error_test_failures, r.stats.jacobian_evals,
                r.stats.linear_setups, r.wall_time_s);
          acc.f1 += f.f1 / seeds;
          acc.f2 += f.f2 / seeds;
          acc.f3 += f.f3 / seeds;
          acc.fv += f.fv / seeds;
          ph += r.monitored_truth.phase_current_rms_a[static_cast<std::size_t>(phase)] / seeds;
          ifr += r.monitored_truth.fault_current_rms_a / seeds;
          wall += r.wall_time_s / seeds;
          if (out)
            std::fprintf(out, "%s,%.3f,%llu,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.4f\n", name, wf,
                         static_cast<unsigned long long>(o.seed), f.f1, f.f2, f.f3, f.fv,
                         r.monitored_truth.phase_current_rms_a[static_cast<std::size_t>(phase)],
                         r.monitored_truth.fault_current_rms_a, r.wall_time_s);
        }
        mean[static_cast<std::size_t>(w)] = acc;
        std::printf("%6.3f %9.4f %9.4f %9.4f %9.5f %11.4f %11.4f %8.4f\n", wf, acc.f1, acc.f2, acc.f3, acc.fv, ph, ifr,
                    wall);
      }
      const int i06 = static_cast<int>(std::lround(0.6 / wf_step));
      if (i06 < n_wf) {
        const Features& a = mean[0];
        const Features& b = mean[static_cast<std::size_t>(i06)];
        std::printf("# ratio W_f=0.6 / W_f=0: f1 %.3f  f2 %.3f  f3 %.3f  fv %.3f\n", b.f1 / a.f1, b.f2 / a.f2,
                    b.f3 / a.f3, a.fv > 0 ? b.fv / a.fv : 0.0);
      }
    }
    if (out) std::fclose(out);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "phm_plant_sweep: %s\n", e.what());
    return 1;
  }
}
