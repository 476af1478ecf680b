// symmetrical_components.hpp: fundamental phasors of a three-phase window and their positive- and
// negative-sequence components, the standard inter-turn short indicator (a shorted turn unbalances the
// phase impedances, so the currents acquire a negative-sequence component).
//
// Method (chosen for short windows at low electrical frequency, see docs/services/feature.md):
//  1. Coarse frequency from the Clarke space vector s[n] = i_alpha + j i_beta of the mean-removed
//     currents: w0 = arg(sum s[n+L] conj(s[n])) / L, first with L = 1, then with L ~ a quarter period
//     for precision. The sign of w0 is the rotation direction (phase sequence a-b-c when positive).
//  2. Refinement: the |w| within +-1 DFT bin (2 pi / N) maximising the energy E(w) that the per-phase
//     model x[n] = A cos(w n) + B sin(w n) + C explains, summed over the three phases (the
//     least-squares / Gaussian maximum-likelihood frequency), by Newton's method on dE/dw = 0: with the
//     centred time index the Gram matrix of the model is known in closed form (Dirichlet kernel), so one
//     pass over the data per iteration gives E, dE/dw and d2E/dw2 exactly (projections of x, t x and
//     t^2 x on e^{jwt}); typically 2-4 passes. When an iterate leaves the interval, E is not concave
//     there, or it does not converge, Brent's method on E (the previous refinement, ~10 passes) decides.
//  3. Phasors X = A - jB (peak amplitude) at that frequency, by linear least squares with the offset C
//     (from the last Newton pass, so no extra pass).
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

enum class Refinement {
  kNone,    // no refinement (no alternating signal, or far below min_cycles)
  kNewton,  // Newton's method converged
  kBrent,   // Brent's method (the reference, or the fallback of Newton's)
};

struct FundamentalFit {
  SequenceStatus status = SequenceStatus::kNoAlternatingSignal;
  double omega_rad_per_sample = 0.0;  // > 0; direction is in forward_rotation
  bool forward_rotation = true;       // phase sequence a-b-c
  double cycles = 0.0;                // electrical cycles in the window
  // Step 3 for the three input phases at omega_rad_per_sample (set whenever a refinement ran).
  std::array<std::complex<double>, 3> phasors{};
  Refinement refinement = Refinement::kNone;
  int passes = 0;  // Newton passes over the data (diagnostics, benchmarks)
};

// Steps 1-3 on three equal-length phases. Precondition: equal lengths, at least 4 samples.
FundamentalFit estimate_fundamental(std::span<const float> a, std::span<const float> b, std::span<const float> c,
                                    double min_cycles);

// The same with the previous refinement, Brent's method on E(w) (tolerance 1e-6 of a bin) and the
// phasors from accumulated normal equations: the reference the Newton refinement is tested and
// measured against (tests/feature, bench/pipeline/fit_compare).
FundamentalFit estimate_fundamental_brent(std::span<const float> a, std::span<const float> b, std::span<const float> c,
                                          double min_cycles);

// Step 3: least-squares phasors (peak amplitude) of three equal-length phases at omega.
std::array<std::complex<double>, 3> fit_phasors(std::span<const float> a, std::span<const float> b,
                                                std::span<const float> c, double omega_rad_per_sample);
// The same by accumulated normal equations solved with an LDLT (the previous implementation).
std::array<std::complex<double>, 3> fit_phasors_reference(std::span<const float> a, std::span<const float> b,
                                                          std::span<const float> c, double omega_rad_per_sample);

struct SequenceComponents {
  std::complex<double> positive;  // I1, peak amplitude
  std::complex<double> negative;  // I2, peak amplitude
  std::complex<double> zero;      // I0
};

// Step 4, with the swap for backward rotation.
SequenceComponents sequence_components(const std::array<std::complex<double>, 3>& phasors, bool forward_rotation);

}  // namespace phm::feature
