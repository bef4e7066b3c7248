// A thin C++17 layer over the C API (include/hfic.h) shared by the examples: RAII handles and
// an exception carrying hfic_last_error_message(). Not part of the library; copy it if useful.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "hfic.h"

namespace hfic {

/// A failed call: the status and the library's message.
struct Error : std::runtime_error {
  HficStatus status;
  Error(HficStatus s, const std::string& what)
      : std::runtime_error(what + ": " + hfic_status_name(s) + ": " + hfic_last_error_message()), status(s) {}
};

/// Throw unless `s` is HFIC_OK.
inline void check(HficStatus s, const char* what) {
  if (s != HFIC_OK) throw Error(s, what);
}

struct ScenarioDeleter {
  void operator()(HficScenario* p) const { hfic_scenario_destroy(p); }
};
struct ControllerDeleter {
  void operator()(HficController* p) const { hfic_controller_destroy(p); }
};
struct SimulatorDeleter {
  void operator()(HficSimulator* p) const { hfic_simulator_destroy(p); }
};
using Scenario = std::unique_ptr<HficScenario, ScenarioDeleter>;
using Controller = std::unique_ptr<HficController, ControllerDeleter>;
using Simulator = std::unique_ptr<HficSimulator, SimulatorDeleter>;

inline Scenario load_scenario(const std::string& path) {
  HficScenario* s = nullptr;
  check(hfic_scenario_load(path.c_str(), &s), "hfic_scenario_load");
  return Scenario(s);
}

inline Controller make_controller(const Scenario& s, const std::string& law) {
  HficController* c = nullptr;
  check(hfic_controller_create(s.get(), law.c_str(), 1.0, &c), "hfic_controller_create");
  return Controller(c);
}

inline Simulator make_simulator(const Scenario& s, const Controller& c) {
  HficSimulator* sim = nullptr;
  check(hfic_simulator_create(s.get(), c.get(), &sim), "hfic_simulator_create");
  return Simulator(sim);
}

}  // namespace hfic
