// symmetrical_components.hpp: fundamental phasors of a three-phase window and their positive- and
// negative-sequence components, the standard inter-turn short indicator (a shorted turn unbalances the
// phase impedances, so the currents acquire a negative-sequence component).
//
// Method (chosen for short windows at low electrical frequency, see docs/services/feature.md):
//  1. Coarse frequency from the Clarke space vector s[n] = i_alpha + j i_beta of the mean-removed
//     currents: w0 = arg(sum s[n+L] conj(s[n])) / L, first with L = 1, then with L ~ a quarter period
//     for precision. The sign of w0 is the rotation direction (phase sequence a-b-c when positive).
//  2. Refinement: golden-section search of |w| within +-1 DFT bin (2 pi / N) maximising the energy that
//     the per-phase model x[n] = A cos(w n) + B sin(w n) + C explains, summed over the three phases
//     (the least-squares / Gaussian maximum-likelihood frequency).
//  3. Phasors X = A - jB (peak amplitude) at that frequency, by linear least squares with the offset C.
//     Unlike a DFT at a bin frequency this is unbiased for a steady sinusoid over a non-integer number of
//     cycles, which is the case at 20 % of maximum speed in a 0.5 s window; below min_cycles the
//     regressors become collinear and the estimate is declared invalid instead of returned.
//  4. I1 = (Xa + a Xb + a^2 Xc) / 3, I2 = (Xa + a^2 Xb + a Xc) / 3, a = exp(j 2 pi / 3). When the field
//     rotates backwards (w0 < 0, sequence a-c-b) the two are swapped: the negative sequence is always the
//     component counter-rotating with respect to the machine.
#pragma once

#include <array>
#include <complex>
#include <cstddef>
#include <span>

namespace phm::feature {

enum class SequenceStatus {
  kOk,
  kNoAlternatingSignal,  // the space vector does not rotate (zero, DC-only or incoherent currents)
  kTooFewCycles,         // fewer than min_cycles electrical cycles in the window
};

struct FundamentalFit {
  SequenceStatus status = SequenceStatus::kNoAlternatingSignal;
  double omega_rad_per_sample = 0.0;  // > 0; direction is in forward_rotation
  bool forward_rotation = true;       // phase sequence a-b-c
  double cycles = 0.0;                // electrical cycles in the window
};

// Steps 1-2 on three equal-length phases. Precondition: equal lengths, at least 4 samples.
FundamentalFit estimate_fundamental(std::span<const float> a, std::span<const float> b,
                                    std::span<const float> c, double min_cycles);

// Step 3: least-squares phasors (peak amplitude) of three equal-length phases at omega.
std::array<std::complex<double>, 3> fit_phasors(std::span<const float> a, std::span<const float> b,
                                                std::span<const float> c, double omega_rad_per_sample);

struct SequenceComponents {
  std::complex<double> positive;  // I1, peak amplitude
  std::complex<double> negative;  // I2, peak amplitude
  std::complex<double> zero;      // I0
};

// Step 4, with the swap for backward rotation.
SequenceComponents sequence_components(const std::array<std::complex<double>, 3>& phasors,
                                       bool forward_rotation);

}  // namespace phm::feature
