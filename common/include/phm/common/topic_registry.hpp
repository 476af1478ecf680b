// topic_registry.hpp: calls a generic function with the C type that belongs to a topic name, so
// tools (phm-probe, phm-watch) can handle every topic of phm.idl without a switch per tool.
#pragma once

#include "phm/common/topics.hpp"

#include <array>
#include <string_view>

namespace phm::dds {

inline constexpr std::array<std::string_view, 8> kAllTopics = {"phm_test_command",   "phm_phase_currents", "phm_force",
                                                               "phm_feature",        "phm_anomaly",        "phm_rul",
                                                               "phm_service_status", "phm_sim_truth"};

// Calls fn.template operator()<T>() for the type of `topic`; returns false for an unknown name.
template <typename Fn>
bool with_topic_type(std::string_view topic, Fn&& fn) {
  auto try_one = [&]<typename T>() {
    if (topic != TopicTraits<T>::kName) return false;
    fn.template operator()<T>();
    return true;
  };
  return try_one.template operator()<phm_TestCommand>() || try_one.template operator()<phm_PhaseCurrentWindow>() ||
         try_one.template operator()<phm_ForceSample>() || try_one.template operator()<phm_FeatureSample>() ||
         try_one.template operator()<phm_AnomalyStatus>() || try_one.template operator()<phm_RulEstimate>() ||
         try_one.template operator()<phm_ServiceStatus>() || try_one.template operator()<phm_SimTruth>();
}

}  // namespace phm::dds
