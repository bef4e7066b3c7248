// Online tuning through the C API: run a law on lwr-sim and, mid-run, ramp the desired-force
// level (force_scale 1 -> 1.5) and the force PI's k_P with hfic_controller_set_tuning, as a
// supervisor or a ros2_control parameter callback would (one small step per tick: a change of
// F_des or stiffness applies at once, so ramp it). Checks that the commanded and the measured
// force follow, writes the log.
//
//   retune <scenario.toml> <law> <out.csv>     (e.g. scenarios/exp2_arc.toml "proposed + PI (eq. 20)")
#include <cmath>
#include <cstdio>
#include <vector>

#include "hfic.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s <scenario.toml> <law> <out.csv>\n", argv[0]);
    return 2;
  }
  try {
    hfic::Scenario scenario = hfic::load_scenario(argv[1]);
    hfic::Controller ctrl = hfic::make_controller(scenario, argv[2]);
    hfic::Simulator sim = hfic::make_simulator(scenario, ctrl);
    const size_t n = hfic_simulator_nv(sim.get());
    const size_t ticks = hfic_simulator_ticks(sim.get());
    const double dt = hfic_scenario_control_period(scenario.get());
    const double t_end = static_cast<double>(ticks) * dt;
    // the ramp: from 45 % to 55 % of the run; measured means over the second before each end
    const double t0 = 0.45 * t_end, t1 = 0.55 * t_end;

    HficTuning initial{};
    hfic::check(hfic_controller_get_tuning(ctrl.get(), &initial), "get_tuning");
    HficTuning tuning = initial;

    std::vector<double> q(n), qd(n), tau_ext(n), tau(n);
    HficSensed sensed{};
    HficDiagnostics diag{};
    double f_des_before = NAN, f_des_after = NAN, sum_before = 0, sum_after = 0;
    size_t k_before = 0, k_after = 0;
    for (size_t k = 0; k < ticks; ++k) {
      hfic::check(hfic_simulator_sense(sim.get(), &sensed, q.data(), qd.data(), tau_ext.data(), n), "sense");
      const double t = sensed.t;
      if (t > t0 && t <= t1) {  // retune between ticks
        const double s = (t - t0) / (t1 - t0);
        tuning.force_scale = initial.force_scale * (1.0 + 0.5 * s);
        tuning.force_feedback.kp = initial.force_feedback.kp + 0.1 * s;
        hfic::check(hfic_controller_set_tuning(ctrl.get(), &tuning), "set_tuning");
      }
      const double* te = sensed.has_tau_ext ? tau_ext.data() : nullptr;
      const double* ft = sensed.has_f_tool ? sensed.f_tool : nullptr;
      hfic::check(hfic_controller_step(ctrl.get(), t, q.data(), qd.data(), n, sensed.f_meas, te, ft, tau.data()),
                  "step");
      hfic::check(hfic_controller_diagnostics(ctrl.get(), &diag), "diagnostics");
      hfic::check(hfic_simulator_apply(sim.get(), tau.data(), n), "apply");
      hfic::check(hfic_simulator_record(sim.get(), ctrl.get()), "record");
      hfic::check(hfic_simulator_integrate(sim.get()), "integrate");
      if (t > t0 - 1.0 && t <= t0) sum_before += sensed.f_meas, ++k_before, f_des_before = diag.f_des;
      if (t > t_end - 1.0) sum_after += sensed.f_meas, ++k_after, f_des_after = diag.f_des;
    }
    hfic::check(hfic_simulator_write_log(sim.get(), argv[3]), "write_log");

    HficTuning final_tuning{};
    hfic::check(hfic_controller_get_tuning(ctrl.get(), &final_tuning), "get_tuning");
    const double before = sum_before / k_before, after = sum_after / k_after;
    std::printf("%s / %s: F_des %.3f -> %.3f N, measured mean %.3f -> %.3f N, k_P %.3f -> %.3f, log %s\n",
                hfic_scenario_name(scenario.get()), hfic_controller_name(ctrl.get()), f_des_before, f_des_after,
                before, after, initial.force_feedback.kp, final_tuning.force_feedback.kp, argv[3]);

    // a refused tuning is an error code with a message, and changes nothing
    HficTuning bad = final_tuning;
    bad.impedance.zeta = -1.0;
    const HficStatus s = hfic_controller_set_tuning(ctrl.get(), &bad);
    std::printf("a negative damping ratio: %s (%s)\n", hfic_status_name(s), hfic_last_error_message());

    const bool ok = s == HFIC_ERR_CONTROL && std::fabs(final_tuning.force_scale - 1.5 * initial.force_scale) < 1e-12 &&
                    std::fabs(after - 1.5 * before) < 0.1 * before;
    if (!ok) std::fprintf(stderr, "the retuned force did not follow\n");
    return ok ? 0 : 1;
  } catch (const hfic::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
