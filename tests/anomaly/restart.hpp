// restart.hpp: runs a series once uninterrupted and once with a serialise/restore at `cut`, so the
// tests can require bit-identical outputs (a service killed and restarted must continue the same).
#pragma once

#include <gtest/gtest.h>

#include "phm/anomaly/detector_factory.hpp"
#include "synthetic.hpp"

namespace phm::anomaly::test {

inline void expect_restart_is_invisible(const DetectorConfig& config, const Series& x, std::size_t cut) {
  auto made_straight = make_detector(config), made_first = make_detector(config);
  ASSERT_TRUE(made_straight.ok() && made_first.ok()) << made_straight.error;
  auto straight = std::move(*made_straight.value);
  auto first = std::move(*made_first.value);
  std::vector<AnomalyResult> expected;
  for (std::size_t i = 0; i < x.feature.size(); ++i) {
    expected.push_back(straight->observe(x.feature[i], x.flight_hours[i]));
  }
  for (std::size_t i = 0; i < cut; ++i) first->observe(x.feature[i], x.flight_hours[i]);
  const std::string state = first->serialize();
  first.reset();  // the process dies
  auto restored = deserialize_detector(state);
  ASSERT_TRUE(restored.ok()) << restored.error;
  Detector& second = **restored.value;
  EXPECT_EQ(second.serialize(), state) << "restore is not a fixed point at cut " << cut;
  for (std::size_t i = cut; i < x.feature.size(); ++i) {
    const AnomalyResult r = second.observe(x.feature[i], x.flight_hours[i]);
    ASSERT_EQ(r, expected[i]) << "diverged at sample " << i << " after a restart at " << cut;
  }
  EXPECT_EQ(second.serialize(), straight->serialize());
}

}  // namespace phm::anomaly::test
