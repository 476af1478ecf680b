// Co-simulation side: one actuator integrating on its own with a replica of the surface state,
// exchanging (force-sensor value, rod position, rod velocity) with its partner at the macro step
// h = 1 / outer_loop_rate_hz. Protocol, per step k = 0 .. macro_steps_per_test - 1:
//     out_k = side.local_output(k);      // values at t_k (sensors sampled at t_k)
//     ... send out_k, receive partner_k ...
//     side.advance(k, partner_k);        // controllers at t_k use partner_k; integrate to t_k+1
// then side.finish(). Both sides build their spec from the same make_pair_test_plan() so that a
// two-process (DDS) deployment needs to carry only the Exchange values.
#pragma once

#include <cstdint>
#include <memory>

#include "phm/plant_sim/test_plan.hpp"
#include "phm/plant_sim/types.hpp"

namespace phm::plant {

class ActuatorModel;
namespace detail {
class PlantSystem;
}

class CoSimActuator {
 public:
  CoSimActuator();
  ~CoSimActuator();
  CoSimActuator(CoSimActuator&&) noexcept;
  CoSimActuator& operator=(CoSimActuator&&) noexcept;

  void begin_test(ActuatorRole role, const ActuatorTestSpec& spec);
  Exchange local_output(std::uint64_t step) const;
  void advance(std::uint64_t step, const Exchange& partner);
  AcquisitionWindow finish();

  std::uint64_t steps_per_test() const { return steps_; }
  ActuatorTruth truth() const;
  SolverStats stats() const;

 private:
  std::unique_ptr<ActuatorModel> model_;
  std::unique_ptr<detail::PlantSystem> system_;
  std::uint64_t steps_ = 0;
  std::uint64_t next_step_ = 0;
};

// In-process co-simulation of the pair (the same PairTestResult as the monolithic run).
PairTestResult run_pair_test_cosim(const PairTestPlan& plan);

}  // namespace phm::plant
