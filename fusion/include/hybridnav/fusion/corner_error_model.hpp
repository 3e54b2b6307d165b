#pragma once
/// \file
/// A statistical model of a runway-corner detector's pixel error, for the
/// video simulated from the geometry: what a detector measured against the
/// renderer's truth (per range bin, in the air and on the ground, per
/// threshold line, along and across each corner's runway edge in the image),
/// drawn afresh in every run or, with a fixed seed, once for a campaign.
///
/// A detector's error is neither white nor the same at every range. Measured
/// on rendered approaches (docs/end_to_end.md): the detector finds a corner
/// where a runway edge crosses a threshold line, so its error and its
/// reported covariance are an ellipse along the edge (the major axis within
/// 1 to 3 degrees of the projected edge, axis ratios 1.7 at 10 km to 9 in the
/// roll-out, where the far corner is placed to 0.02 px across the edge and
/// 1 px along it); the error grows along the edge where the view grazes the
/// runway; it is correlated over seconds (the scene's sub-pixel phase
/// changes slowly) and between the two corners of one line. The thesis
/// simulates its video with white noise of one figure (thesis 4.1.8.4,
/// 6.2.1.4); with that, a geometry run cannot predict an image run. This
/// model keeps the white noise's single mechanism (one error per corner and
/// frame) and adds the measured structure, in each corner's edge frame
/// (axis 0 along the projected runway edge, oriented to +u; axis 1 across
/// it, the along axis turned +90 degrees):
///
///   e_left  = s(r) (sqrt((1 + rho) / 2) z_common + sqrt((1 - rho) / 2) z_diff)
///   e_right = s(r) (sqrt((1 + rho) / 2) z_common - sqrt((1 - rho) / 2) z_diff)
///
/// per line and axis, where s(r) is the error's standard deviation in the
/// range bin of the corner, rho(r) the left-right correlation there, and
/// z_common, z_diff independent unit-variance processes, each the sum of
/// first-order Gauss-Markov components (variance `fraction`, correlation
/// time `tau_s`) and a white rest. Then each corner's error has variance
/// s(r)^2, the pair correlation rho(r), and the autocorrelation
/// sum_j fraction_j exp(-dt / tau_j). To that a detector's systematic error
/// is added, `mean_px` per bin, in physical directions that are the same for
/// the left and the right corner: along the edge towards the runway's far end
/// and across it away from the runway (outward). A detector that sees the
/// runway narrower than it is has a negative mean across; one that sees its
/// far line farther, a positive mean along. The filter is given
/// `reported_px`, what the detector reported in the same bin, along and
/// across the edge.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hybridnav/fusion/random.hpp"

namespace hybridnav::fusion {

struct CornerErrorAxis {
  /// One per range bin (CornerErrorModel::range_edges_m), px: the error's
  /// standard deviation, and the sigma the detector reports (the filter's).
  std::vector<double> sigma_px;
  std::vector<double> reported_px;
  /// One per range bin: the correlation of the left and the right corner's
  /// errors in one frame (near -1 where the line's apparent width is wrong,
  /// near +1 where the whole line is off).
  std::vector<double> pair_correlation;
  /// One per range bin, px, or empty (no systematic error): the error's mean,
  /// along the edge towards the far end or across it outward (the same
  /// physical direction for both corners of a line, unlike the random part's
  /// edge frame). sigma_px is then the deviation about it.
  std::vector<double> mean_px;
  struct Component {
    double fraction = 0.0;  ///< share of the variance, in [0, 1]
    double tau_s = 1.0;     ///< correlation time
  };
  /// The slowly varying parts; the remaining share of the variance is white.
  std::vector<Component> components;
};

struct CornerErrorModel {
  /// Ascending upper edges of the range bins (m); the last bin is open, so
  /// there is one bin more than edges.
  std::vector<double> range_edges_m;
  /// [phase][line][axis]: phase 0 in the air, 1 on the ground (the roll-out:
  /// from a camera 3 to 5 m high the runway is seen at grazing angles, and
  /// the far line's errors are not those of the same range in the air);
  /// line 0 the near (landing) threshold, 1 the far end; axis 0 along the
  /// corner's runway edge, 1 across it.
  std::array<std::array<std::array<CornerErrorAxis, 2>, 2>, 2> phases;
  std::size_t bins() const { return range_edges_m.size() + 1; }
  std::size_t bin(double range_m) const;
  /// The covariance the filter is given for a corner of `line` at range_m,
  /// px^2, in pixels: the reported sigmas along and across `along`, the unit
  /// direction of the corner's runway edge in the image.
  Eigen::Matrix2d reported(bool on_ground, int line, double range_m, const Eigen::Vector2d& along) const;
  /// Throws std::invalid_argument naming the field and what is accepted.
  void validate() const;
};

/// The line (0 near, 1 far) and side (0 left, 1 right) of a threshold corner
/// named as runwayCorners_e names them; nothing for another landmark.
std::optional<std::array<int, 2>> cornerLineSide(const std::string& name);

/// The model's edge frame at a corner: the unit direction `edge_px` (any
/// sign) oriented to +u (+v when vertical), and the across axis (+90 deg).
std::array<Eigen::Vector2d, 2> edgeFrame(const Eigen::Vector2d& edge_px);

/// Draws a CornerErrorModel's errors for the four threshold corners, frame
/// after frame, from its own seeded stream. The processes run on while the
/// corners are out of view (exact Gauss-Markov steps over any interval).
class CornerErrorProcess {
 public:
  CornerErrorProcess(CornerErrorModel model, std::uint64_t seed);
  /// Moves every process to time t_s (>= the last time) and draws the frame's white parts.
  void advance(double t_s);
  /// The pixel error (u, v) of the corner on `line`, `side` at range_m, this
  /// frame, for `along` the direction in the image of its runway edge from
  /// the corner towards the edge's other end (towards the far end for a near
  /// corner, the near end for a far one: the sign places mean_px).
  Eigen::Vector2d error(bool on_ground, int line, int side, double range_m, const Eigen::Vector2d& along) const;
  const CornerErrorModel& model() const { return model_; }

 private:
  CornerErrorModel model_;
  RandomStream rng_;
  std::optional<double> t_s_;
  /// [phase][line][axis][mode]: mode 0 common, 1 differential; the components' states.
  template <typename T>
  using PerMode = std::array<std::array<std::array<std::array<T, 2>, 2>, 2>, 2>;
  PerMode<std::vector<double>> state_;
  PerMode<double> z_{};  // this frame's unit-variance values
};

}  // namespace hybridnav::fusion
