// features.hpp: the health features of one monitored window.
//
//  f1 = (1/3) sum_p RMS_p                        (Eq. 14), RMS_p = sqrt((1/n_s) sum_j i_j^2)   (Eq. 15)
//  f2 = (1/3) sum_k dRMS_k                       (Eq. 14), dRMS = [|R1-R2|, |R1-R3|, |R2-R3|]   (Eq. 16)
//  f3 = max(dRMS) - min(dRMS)                    (Eq. 14)
//  fv = std_p( RMS(i_p - ihat_p) / (RMS(v_p) + V_off) )                                          (Eq. 28)
//  i_pos, i_neg: positive/negative-sequence current magnitudes, neg_seq_ratio = i_neg / i_pos,
//  z_neg = |V2| / |I2| (symmetrical_components.hpp).
// All in SI units (A, ohm). A value that cannot be computed from the window is NaN, never a guess.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <string_view>

#include "phm/feature/symmetrical_components.hpp"
#include "phm/feature/window.hpp"

namespace phm::feature {

enum class StdKind {
  kSample,      // divide by (3 - 1): MATLAB's std(), which the paper's Eq. 28 results were computed with
  kPopulation,  // divide by 3
};

struct FeatureOptions {
  double v_off_v = 0.1;  // V_off of Eq. 28: keeps the ratio finite at near-zero voltage
  StdKind fv_std = StdKind::kSample;
  double min_cycles = 1.0;              // fewer electrical cycles: sequence features are NaN
  double min_neg_seq_current_a = 1e-9;  // below this |I2|, z_neg is NaN (division by ~0)
  // kBrent: the previous frequency refinement and phasor fit (estimate_fundamental_brent), for
  // comparisons only; the service uses the default.
  Refinement refinement = Refinement::kNewton;
};

struct Features {
  double f1 = 0.0;                                                  // A
  double f2 = 0.0;                                                  // A
  double f3 = 0.0;                                                  // A
  double fv = std::numeric_limits<double>::quiet_NaN();             // dimensionless (A/V scaled); NaN without v, î
  double i_pos_a = std::numeric_limits<double>::quiet_NaN();        // peak amplitude of the positive sequence
  double i_neg_a = std::numeric_limits<double>::quiet_NaN();        // peak amplitude of the negative sequence
  double neg_seq_ratio = std::numeric_limits<double>::quiet_NaN();  // i_neg_a / i_pos_a
  double z_neg_ohm = std::numeric_limits<double>::quiet_NaN();      // |V2| / |I2|; NaN without v
  // Diagnostics of the phasor estimate.
  std::array<double, 3> rms_a{};  // Eq. 15 per phase
  SequenceStatus sequence_status = SequenceStatus::kNoAlternatingSignal;
  double fundamental_hz = std::numeric_limits<double>::quiet_NaN();  // signed: < 0 for a-c-b rotation
  double electrical_cycles = 0.0;
};

// Precondition: validate_window(window, limits) returned nothing (equal lengths >= 4, finite samples,
// positive finite sample rate). Never throws; cost O(n): about 10 passes over the window (RMS,
// validation-free sums, 2 coarse-frequency passes, 2-4 Newton passes, 1 voltage phasor pass).
Features compute_features(const WindowView& window, const FeatureOptions& options);

// The feature table: every place that names, stores, prints or thresholds a feature reads its row (the
// services' configurations, phm-feature's samples, phm-eval, phm-ema-sim's JSON, phm-prognostics's default
// threshold).
struct FeatureInfo {
  std::string_view name;      // what a configuration selects (the "feature" keys)
  double Features::*member;   // its value in Features
  std::string_view json_key;  // its key in JSON outputs: the name of its phm_FeatureSample member (phm.idl)
  std::string_view unit;
  // phm-prognostics's default failure threshold: the feature's mean at the end-of-life fault ratio W_f = 0.6
  // in our plant model (as the paper's 24 A was in its own), measured by
  //   phm-feature-analysis --levels 15 --seeds 40 --seed 1   (docs/services/feature.md); NaN: none.
  double failure_threshold;
};
inline constexpr double kNoThreshold = std::numeric_limits<double>::quiet_NaN();
inline constexpr std::array<FeatureInfo, 8> kFeatureTable{{
    {"f1", &Features::f1, "f1", "A", 11.50},
    {"f2", &Features::f2, "f2", "A", 0.543},
    {"f3", &Features::f3, "f3", "A", 0.660},
    {"fv", &Features::fv, "fv", "", 0.0234},
    {"i_pos", &Features::i_pos_a, "i_pos_a", "A", kNoThreshold},
    {"i_neg", &Features::i_neg_a, "i_neg_a", "A", 0.685},
    {"neg_seq_ratio", &Features::neg_seq_ratio, "neg_seq_ratio", "", 0.0440},
    {"z_neg", &Features::z_neg_ohm, "z_neg_ohm", "ohm", 10.32},
}};

// The names a configuration may select, in the table's order.
inline constexpr std::array<std::string_view, kFeatureTable.size()> kFeatureNames = [] {
  std::array<std::string_view, kFeatureTable.size()> n{};
  for (std::size_t i = 0; i < n.size(); ++i) n[i] = kFeatureTable[i].name;
  return n;
}();
// The row of a name; nullptr for an unknown one.
const FeatureInfo* feature_info(std::string_view name);
bool is_feature_name(std::string_view name);
// A configuration check of a feature name (service::Parameters): nullopt if it is one, else why not.
std::optional<std::string> check_feature_name(const std::string& name);
// The value of the named feature (may be NaN when not computable); nullopt for an unknown name.
std::optional<double> feature_value(const Features& features, std::string_view name);

}  // namespace phm::feature
