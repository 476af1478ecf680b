// feature_field.hpp: the FeatureSample field a service runs on, by the feature's name (the names of
// phm::feature::kFeatureNames), so configuration can select the feature of detection and prognosis.
#pragma once

#include "phm.h"

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace phm::idl {

// The names feature_field() knows.
inline constexpr std::array<std::string_view, 8> kFeatureFieldNames{"f1",    "f2",    "f3",            "fv",
                                                                    "i_neg", "i_pos", "neg_seq_ratio", "z_neg"};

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

// A configuration check of a feature name (service::Parameters): nullopt if feature_field() knows it.
inline std::optional<std::string> check_feature_name(const std::string& name) {
  if (feature_field(phm_FeatureSample{}, name)) return std::nullopt;
  std::string known;
  for (std::string_view n : kFeatureFieldNames) known += (known.empty() ? "" : ", ") + std::string(n);
  return "must be a feature name (" + known + "), not \"" + name + "\"";
}

}  // namespace phm::idl
