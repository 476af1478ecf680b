// particle_filter_detector.hpp: the particle-filter anomaly detector of paper §5.3 (Orchard 2007).
//
// State model (Eq. 18): discrete fault mode x_d in {healthy, turn-to-turn short} and continuous fault
// ratio x_c = W_f in [0, max_fault_ratio].
//   f_b: healthy -> fault with p_healthy_to_fault, a new fault starts at W_f ~ U(0, onset_max_fault_ratio);
//        fault -> healthy with p_fault_to_healthy (W_f = 0). The return path keeps the prior fault mass
//        bounded on a long healthy series instead of creeping to 1.
//   f_t: faulty W_f random walk, W_f += process_noise_std N(0, 1), clamped.
//   h_t: feature = map(1 - W_f) (Eq. 19) + Student-t(dof) noise of scale sigma (non-Gaussian).
// SIR update (Eq. 22) in the log domain, systematic resampling when the effective sample size falls
// below half the particle count. Confidence = the fault-mode probability mass; detection when it reaches
// confidence_level. With calibrate_from_baseline the first baseline_size values set the map offset
// (map(1) = baseline median) and sigma (1.4826 MAD), as the data-driven detector does, so per-actuator
// offsets of the healthy level do not read as faults.
// Random numbers: std::mt19937_64, converted with explicit formulas (no std:: distributions, whose
// hidden caches and library-specific algorithms would break bit-identical restarts).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "phm/anomaly/detector.hpp"

namespace phm::anomaly {

class ParticleFilterDetector final : public Detector {
 public:
  enum class Mode : std::uint8_t { kHealthy = 0, kTurnToTurn = 1 };
  struct Particle {
    Mode mode = Mode::kHealthy;
    double fault_ratio = 0.0;  // W_f
    double weight = 0.0;       // normalised
    bool operator==(const Particle&) const = default;
  };

  static Result<ParticleFilterDetector> create(const DetectorConfig& config);
  static Result<ParticleFilterDetector> deserialize(const std::string& json);

  AnomalyResult observe(double feature, double flight_hours) override;
  AnomalyResult last_result() const override { return last_; }
  const DetectorConfig& config() const override { return config_; }
  std::string serialize() const override;

  const std::vector<Particle>& particles() const { return particles_; }
  // Weighted mean W_f over the faulty particles (NaN when there are none).
  double fault_ratio_estimate() const;
  double noise_scale() const { return noise_scale_; }
  const CubicMap& effective_map() const { return map_; }

 private:
  explicit ParticleFilterDetector(DetectorConfig config);
  double uniform01();  // [0, 1), 53 bits
  double standard_normal();
  void start_filter();
  void resample();

  DetectorConfig config_;
  std::mt19937_64 rng_;
  std::vector<double> baseline_;
  bool filtering_ = false;
  CubicMap map_;
  double noise_scale_ = 1.0;
  std::vector<Particle> particles_;
  AnomalyResult last_;
  std::uint64_t samples_used_ = 0;
};

}  // namespace phm::anomaly
