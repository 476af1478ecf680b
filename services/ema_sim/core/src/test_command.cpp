#include "phm/ema_sim/test_command.hpp"

#include "phm/plant_sim/exposure.hpp"

namespace phm::ema_sim {

plant::TestOptions test_options(const PlantSettings& settings, std::uint64_t seed, double ambient_c) {
  plant::TestOptions opt;
  opt.seed = seed;
  opt.inverter = settings.inverter;
  opt.fault_model = settings.fault_model;
  opt.ambient_temp_c = ambient_c;
  opt.voltage_sensors = settings.voltage_sensors;
  opt.execution = plant::ExecutionMode::kCoSimulation;
  plant::apply_plant_path(settings.plant_path, opt);
  return opt;
}

ScreenedSegments screen_segments(const std::vector<SegmentInput>& reported) {
  ScreenedSegments out;
  out.flown.reserve(reported.size());
  for (const SegmentInput& seg : reported) {
    if (const char* why = plant::segment_problem(seg.flight())) {
      out.refused.push_back(std::string("bad_segment: ") + why);
    } else {
      out.flown.push_back(seg);
    }
  }
  return out;
}

}  // namespace phm::ema_sim
