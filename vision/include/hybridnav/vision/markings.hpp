#pragma once
/// \file
/// Verification of a runway hypothesis against its painted markings.
///
/// The outline the detector finds is where the pavement meets what surrounds
/// it; paved shoulders, a blast pad or a stopway before the threshold move
/// that outline off the runway. The markings do not move: on every
/// instrument runway the side stripes run along its edges (their outer edges
/// on the runway's edges) and the threshold stripes begin 6 m past the
/// threshold and run 30 m along it (ICAO Annex 14, Vol. I, 5.2.4 and 5.2.7;
/// the renderer draws them so, render/src/scene.cpp). Both are white, the
/// brightest paint on the pavement, whatever the ground cover.
///
/// Given the hypothesis' edges and near line, in the grey level:
///  1. each edge's side stripe: on lines parallel to the near line, the first
///     bright ridge inward from the hypothesised edge; its outer boundary (the
///     gradient peak on the outside of the ridge) is the runway's edge. Where
///     these boundary points lie inside the hypothesised edge by more than the
///     two lines' uncertainties allow, the edge is replaced by the line fitted
///     to them (paved shoulders);
///  2. the threshold stripes: going up the runway's axis from the near line,
///     the first band of transverse lines crossed by several regularly spaced
///     bright runs. Its start (6 m) and end (36 m), with the edges' vanishing
///     point, give the threshold's image position by the cross-ratio of four
///     points on a line, exact in a pinhole image of a flat runway: a point s
///     metres along the axis lies at d(s) = C / (A + s) from the vanishing
///     point. Where the threshold so found lies beyond the hypothesised near
///     line by more than its uncertainty, the near line is moved there
///     (a blast pad or a displaced threshold's pavement);
///  3. where the threshold stripes are not found, where the side stripes
///     begin: both edges' stripes beginning well above the near line bound
///     the threshold between the pavement's start and theirs (a stopway or a
///     blast pad has none), and the near line moves to the middle of that
///     interval with its uniform spread as variance;
///  4. where neither confirms the runway (the markings finer than a scan line
///     resolves, a few kilometres out), the same markings in profiles averaged
///     along the runway: each side stripe at one fraction of the width on
///     every scan line, the threshold stripes' band at one distance up the
///     axis across the whole width (grey level only, MarkingOptions::grey).
/// The thesis (section 4.3) takes the pavement's outline for the runway;
/// real runways are not that clean.
///
/// Steps 1 to 3 run only where the markings are resolved (the stripes at least
/// about 1.2 px wide); elsewhere the hypothesis is neither confirmed nor
/// changed, and the result says so.
#include "hybridnav/vision/detector.hpp"

namespace cv {
class Mat;
}

namespace hybridnav::vision {

struct MarkingOptions {
  double contrast_dn = 20.0;        ///< a white marking exceeds the pavement beside it by this (8-bit grey)
  double stripes_min_width_px = 40; ///< runway width at the near line from which the stripes are sought
  double max_shoulder = 0.3;        ///< the side stripe is sought this far inside an edge (fraction of the width)
  double sides_min_width_px = 4;    ///< runway width from which a scan line counts as a try for the side stripes
  /// The hypothesis is the grey level's outline (every paved surface alike).
  /// Its edge may lie inside its side stripe (a runway darker than its
  /// surroundings, taken at the white stripe's inner edge): the stripe is
  /// sought from a stripe's width plus 1.5 px outside (2 px at least) and an
  /// edge is moved outwards onto it too; and step 4 seeks markings too fine
  /// for one scan line in averaged profiles.
  bool grey = false;
};

/// MarkingEvidence (what the markings said) is declared in detector.hpp.

/// Checks (and where the markings contradict it, corrects) the lines of a
/// hypothesis. `grey` is a CV_32F grey-level image (8-bit scale) whose pixel
/// (0, 0) is image pixel (offset_u, offset_v); lines in image pixels (u right,
/// v down). `near_line` may be null (past the threshold: the side stripes are
/// then checked from the far line down); the threshold stripes need it.
/// `left`, `right` and `*near_line` are replaced by the marking-derived lines
/// where the evidence says so, with the variances of the new fits.
MarkingEvidence verifyMarkings(const cv::Mat& grey, int offset_u, int offset_v, ImageLine& left, ImageLine& right,
                               ImageLine* near_line, const ImageLine* far_line, const MarkingOptions& options = {});

}  // namespace hybridnav::vision
