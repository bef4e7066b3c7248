// Run one law of a scenario on lwr-sim through the C API and write the log, the loop a C++
// controller (ros2_control, libfranka) runs against the simulator:
//   sense -> controller step -> apply -> record -> integrate, once per control tick.
// With the whole duration it writes the CSV `hfic run` writes for that law, byte for byte.
//
//   run_law <scenario.toml> <law> <out.csv> [seconds]
//
// Build (from the repository root, after cargo build --release -p hfic-capi):
//   g++ -std=c++17 -O2 -I crates/capi/include examples/cpp/run_law.cpp
//       -L target/release -lhfic -Wl,-rpath,$PWD/target/release -o run_law
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "hfic.hpp"

int main(int argc, char** argv) {
  if (argc < 4 || argc > 5) {
    std::fprintf(stderr, "usage: %s <scenario.toml> <law> <out.csv> [seconds]\n", argv[0]);
    return 2;
  }
  try {
    hfic::Scenario scenario = hfic::load_scenario(argv[1]);
    hfic::Controller ctrl = hfic::make_controller(scenario, argv[2]);
    hfic::Simulator sim = hfic::make_simulator(scenario, ctrl);

    const size_t n = hfic_simulator_nv(sim.get());
    size_t ticks = hfic_simulator_ticks(sim.get());
    if (argc == 5) {
      const double seconds = std::atof(argv[4]);
      const double dt = hfic_scenario_control_period(scenario.get());
      const size_t wanted = static_cast<size_t>(std::llround(seconds / dt));
      if (!(seconds > 0.0) || wanted > ticks) {
        std::fprintf(stderr, "seconds: in (0, %g]\n", hfic_scenario_duration(scenario.get()));
        return 2;
      }
      ticks = wanted;
    }

    // every buffer allocated once, before the loop (the calls in it allocate nothing)
    std::vector<double> q(n), qd(n), tau_ext(n), tau(n);
    HficSensed sensed{};
    HficDiagnostics diag{};
    double f_err_max = 0.0;
    for (size_t k = 0; k < ticks; ++k) {
      hfic::check(hfic_simulator_sense(sim.get(), &sensed, q.data(), qd.data(), tau_ext.data(), n), "sense");
      // NaN f_meas / NULL arrays: not measured (what the simulated sensor gives is passed on)
      const double* te = sensed.has_tau_ext ? tau_ext.data() : nullptr;
      const double* ft = sensed.has_f_tool ? sensed.f_tool : nullptr;
      hfic::check(hfic_controller_step(ctrl.get(), sensed.t, q.data(), qd.data(), n, sensed.f_meas, te, ft,
                                       tau.data()),
                  "step");
      hfic::check(hfic_simulator_apply(sim.get(), tau.data(), n), "apply");
      hfic::check(hfic_simulator_record(sim.get(), ctrl.get()), "record");
      hfic::check(hfic_simulator_integrate(sim.get()), "integrate");
      hfic::check(hfic_controller_diagnostics(ctrl.get(), &diag), "diagnostics");
      if (!std::isnan(sensed.f_meas) && sensed.t >= 1.0) f_err_max = std::fmax(f_err_max, std::fabs(sensed.f_meas - diag.f_des));
    }
    hfic::check(hfic_simulator_write_log(sim.get(), argv[3]), "write_log");
    std::printf("%s / %s: %zu ticks to t = %g s, max |F_meas - F_des| from 1 s: %.4g N, log %s\n",
                hfic_scenario_name(scenario.get()), hfic_controller_name(ctrl.get()), ticks,
                hfic_simulator_time(sim.get()), f_err_max, argv[3]);
    return 0;
  } catch (const hfic::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}
