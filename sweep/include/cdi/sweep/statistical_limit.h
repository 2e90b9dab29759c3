#pragma once
/// @file
/// The statistical limit of detection delay (docs/theory/statistical-limit.md): the delay of a
/// clairvoyant matched-filter detector that knows the onset t0, the force's
/// effect on the encoders and the sensor noise, and uses the same encoders.
///
/// Signal: Δy_k = y_k(with force) − y_k(without), the closed-loop change of
/// every encoder reading the detectors get (link angles q; on a flexible arm
/// also the motor angles θ), from two noise-free runs that differ only in the
/// force. A clamp with a noisy sensor (sweep_runner.cc): the plant's own
/// readings of two runs with that sensor and the same noise, with and
/// without the obstacle, from the run's own onset: at creep speed the
/// contact starts and grows as the arm's tracking error, which the noise
/// drives, lets it. Noise: each reading carries white noise of variance
///   σ² = σ_n² + δ²/12,   δ = 2π / counts_per_rev
/// (white noise plus uniform quantization, which is white from sample to
/// sample at speed; holding still it is not, and the Gaussian bound is then
/// optimistic). The matched filter over samples t0 ≤ t_k ≤ t0 + T has
///   SNR(T) = sqrt(Σ_k ‖Δy_k‖² / σ²).
/// A detector that tests once per sample at false-alarm rate R [1/h] and
/// sample rate f_s has a false-alarm probability α = R / (3600 f_s) per test;
/// at SNR = z(R) = Φ⁻¹(1 − α) the clairvoyant test detects with probability
/// 1/2. The limit at rate R is therefore the median delay
///   T*(R) = min { t_k − t0 : SNR(t_k − t0) ≥ z(R) },
/// below which no detector with these sensors has its median delay at that
/// rate. Ideal sensors (σ = 0): the first sample at which any reading —
/// there the velocities are measured too, not differenced — has moved by
/// more than 1e-12 (rad, rad/s; ≈ 100× the rounding of these numbers).

#include <optional>
#include <vector>

#include "cdi/model/types.h"
#include "cdi/plant/sensor_model.h"

namespace cdi::sweep {

/// σ of one encoder reading, sqrt(σ_n² + δ²/12) [rad]: the limit's model.
/// @param profile the sensor profile (position noise, counts per revolution)
/// @returns σ [rad], ≥ 0
double EncoderNoiseStd(const plant::SensorProfile& profile);

/// σ_n alone [rad]: the strict bound's model. Quantization is a function of
/// the noisy angle, so by the data-processing inequality no detector on the
/// quantized readings beats the clairvoyant test on the unquantized noisy
/// ones: the delay at σ_n is a bound, the one at sqrt(σ_n² + δ²/12) (white
/// quantization) the approximation the limit states. Coarse encoders whose
/// noise does not dither the quantization (σ_n ≪ δ) can beat the
/// approximation: measured with 2¹⁴ counts/rev and σ_n = 10 µrad.
/// @param profile the sensor profile (its position noise)
/// @returns σ_n [rad], ≥ 0
double EncoderBoundStd(const plant::SensorProfile& profile);

/// z(R) = Φ⁻¹(1 − R / (3600 f_s)): the matched-filter threshold for a false-
/// alarm rate R [1/h] at sample rate f_s [Hz]; 0 when α ≥ 1/2.
/// @param rate_per_hour the false-alarm rate R [1/h], > 0
/// @param sample_rate the sample rate f_s [Hz], > 0
/// @returns z(R) [−], ≥ 0
double MatchedFilterThreshold(double rate_per_hour, double sample_rate);

/// T*(z) for each z: the delay [s] from onset sample `onset` to the first
/// sample at which SNR ≥ z, or empty if it is not reached by the last sample.
/// `delta[k]` is Δy at sample k (all readings stacked), `t[k]` its time.
/// @param t the samples' times [s], increasing
/// @param delta Δy per sample (every reading stacked), as many as `t`
/// @param onset the force's onset sample, 0-based index into `t`
/// @param sigma σ of one reading [rad]; 0: ideal sensors
/// @param z the matched-filter thresholds [−]
/// @returns one delay per entry of `z` [s], empty where not reached
std::vector<std::optional<double>> LimitDelays(const std::vector<double>& t, const std::vector<Eigen::VectorXd>& delta,
                                               std::size_t onset, double sigma, const std::vector<double>& z);

}  // namespace cdi::sweep
