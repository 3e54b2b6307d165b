# Runway detector parameters for point-sampled frames (render --msaa 1, one
# sample per pixel): the built-in defaults (vision/detector.hpp), which
# `hybridnav tune` chose on the 14L approach rendered point-sampled; an edge
# along a pixel row is known to a whole row (edge_quantisation_px 1), and the
# partial-area estimators have no areas to read (docs/detector.md).
edge_quantisation_px: 1
far_end_by_grey: 0
area_edges: 0
