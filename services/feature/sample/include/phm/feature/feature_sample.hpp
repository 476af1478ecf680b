// feature_sample.hpp: the feature table (phm/feature/features.hpp) on the bus: the phm_FeatureSample member
// of each row, for the services that publish and read features (target phm_feature_sample).
#pragma once

#include "phm.h"
#include "phm/feature/features.hpp"

#include <array>
#include <optional>
#include <string_view>

namespace phm::feature {

// phm_FeatureSample's member of each row of kFeatureTable, in its order (its name is the row's json_key;
// FeatureSample.MembersAreTheTablesJsonKeys checks them against the IDL's own JSON form).
inline constexpr std::array<double phm_FeatureSample::*, kFeatureTable.size()> kSampleMembers{
    &phm_FeatureSample::f1,
    &phm_FeatureSample::f2,
    &phm_FeatureSample::f3,
    &phm_FeatureSample::fv,
    &phm_FeatureSample::i_pos_a,
    &phm_FeatureSample::i_neg_a,
    &phm_FeatureSample::neg_seq_ratio,
    &phm_FeatureSample::z_neg_ohm};

// Every feature of `f` into `s`.
inline void set_features(phm_FeatureSample& s, const Features& f) {
  for (std::size_t i = 0; i < kFeatureTable.size(); ++i) s.*kSampleMembers[i] = f.*kFeatureTable[i].member;
}

// The named feature of a sample; nullopt for an unknown name.
inline std::optional<double> sample_feature(const phm_FeatureSample& s, std::string_view name) {
  for (std::size_t i = 0; i < kFeatureTable.size(); ++i) {
    if (kFeatureTable[i].name == name) return s.*kSampleMembers[i];
  }
  return std::nullopt;
}

}  // namespace phm::feature
