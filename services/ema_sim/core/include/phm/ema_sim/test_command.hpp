// test_command.hpp: what one test command does to one simulated actuator, as rules both phm-ema-sim
// (on_command) and phm-eval (fly_life) call, so the offline evaluation flies exactly what the bus does.
//
// The order is: screen the command's segments (screen_segments), age the windings by the flown ones
// (apply_missions in degradation.hpp), then run the pair test with test_options() in co-simulation.
#pragma once

#include "phm/ema_sim/degradation.hpp"
#include "phm/plant_sim/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace phm::ema_sim {

// The simulator's plant settings (phm-ema-sim keys `inverter`, `fault_model`, `voltage_sensors`,
// `plant`). Both processes of a pair must run the same settings.
struct PlantSettings {
  plant::InverterLevel inverter = plant::InverterLevel::kAveraged;
  plant::FaultModel fault_model = plant::FaultModel::kInterTurn;
  plant::PlantPath plant_path = plant::PlantPath::kReference;
  bool voltage_sensors = true;
};

// The options of the test a command asks for: its seed and ground temperature, the settings, and the
// co-simulation execution (each process integrates its own actuator).
[[nodiscard]] plant::TestOptions test_options(const PlantSettings& settings, std::uint64_t seed, double ambient_c);

// A command's segments split into those the windings age by (every possible one, in order) and the
// reasons the others were refused (plant::segment_problem); nothing of a refused segment ages them.
struct ScreenedSegments {
  std::vector<SegmentInput> flown;
  std::vector<std::string> refused;  // "bad_segment: <reason>", one per refused segment
};
[[nodiscard]] ScreenedSegments screen_segments(const std::vector<SegmentInput>& reported);

}  // namespace phm::ema_sim
