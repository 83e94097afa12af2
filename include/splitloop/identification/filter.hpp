#pragma once
// Offline signal processing for identification: a Butterworth low-pass run
// forward and backward (zero phase: the log is not real time, so the filter
// may look ahead), and derivatives by central differences.

#include <array>
#include <vector>

namespace splitloop::identification {

/// One second-order section, transposed direct form II:
///   y = b0 x + z1;  z1 = b1 x - a1 y + z2;  z2 = b2 x - a2 y.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

/// A Butterworth low-pass of even order (2, 4, 6, 8) by the bilinear
/// transform with the cutoff pre-warped: |H| = 1/sqrt(2) at cutoff_hz exactly.
/// Throws splitloop::Error unless 0 < cutoff_hz < rate_hz / 2.
class Butterworth {
 public:
  Butterworth(int order, double cutoff_hz, double rate_hz);
  const std::vector<Biquad>& sections() const noexcept { return sections_; }
  /// |H(f)| of one pass at frequency f [Hz].
  double gain(double f_hz) const noexcept;
  /// Forward and backward over `x` (in place): zero phase, |H|^2. The ends
  /// are extended by odd reflection over `pad` samples (default: three time
  /// constants of the cutoff) so that the filter starts settled.
  void filtfilt(std::vector<double>& x, int pad = -1) const;
  /// The same on column `col` of a row-major table of `stride` values per row.
  void filtfilt(std::vector<double>& table, int stride, int col) const;

 private:
  void pass(std::vector<double>& x) const noexcept;
  std::vector<Biquad> sections_;
  double cutoff_hz_, rate_hz_;
  int order_;
};

/// Central differences of column `col` of a row-major table sampled every h
/// seconds; one-sided at the two ends. Writes first and second derivatives.
void differentiate(const std::vector<double>& table, int stride, int col, double h,
                   std::vector<double>& d1, std::vector<double>& d2);

}  // namespace splitloop::identification
