// feature_field.hpp: the FeatureSample field a service runs on, by the feature's name (the names of
// phm::feature::kFeatureNames), so configuration can select the feature of detection and prognosis.
#pragma once

#include "phm.h"

#include <optional>
#include <string_view>

namespace phm::idl {

inline std::optional<double> feature_field(const phm_FeatureSample& s, std::string_view name) {
  if (name == "f1") return s.f1;
  if (name == "f2") return s.f2;
  if (name == "f3") return s.f3;
  if (name == "fv") return s.fv;
  if (name == "i_neg") return s.i_neg_a;
  if (name == "i_pos") return s.i_pos_a;
  if (name == "neg_seq_ratio") return s.neg_seq_ratio;
  if (name == "z_neg") return s.z_neg_ohm;
  return std::nullopt;
}

}  // namespace phm::idl
