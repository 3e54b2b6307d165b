# Runway detector parameters for the renderer's default frames (4 samples per
# pixel, render.msaa 4): what `hybridnav tune` chose on the 14L approach
# (scripts/detector_campaign.sh, assets/detector/tune_grid.yaml), with the
# base parameters that campaign sets for anti-aliased frames. The 14R sequence
# these are scored on was never used to choose them (docs/detector.md).
# `detect`, `eval-detector` and `run --video images` use this file when no
# --params is given; scripts/detector_campaign.sh -w rewrites it. Parameters
# not listed keep the built-in defaults (vision/detector.hpp); for point-sampled
# frames (--msaa 1) use assets/detector/point_sampled.yaml.
edge_quantisation_px: 0.25   # 1 / samples per pixel
far_end_by_grey: 1
area_edges: 1
blur_sigma_px: 0.4
refine_blur_sigma_px: 0.4
profile_half_px: 3
error_correlation_px: 1
max_pavement_level: 30
covariance_scale: 2
max_sigma_px: 1
