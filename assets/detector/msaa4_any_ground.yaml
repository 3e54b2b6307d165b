# Runway detector parameters for 4x anti-aliased frames (render.msaa 4) whose
# ground may not be green: assets/detector/msaa4.yaml with the contrast image
# chosen per frame (channel 2: the vegetation index where its Otsu split is at
# least min_vegetation_split, 35 by default, else the grey level, which reports
# only a runway its painted markings confirm, near corners only), the
# smoothing raised to 0.4 px per DN of the noise measured in the frame, and the
# Canny thresholds to 4 times the median gradient on textured ground. Not the
# default: on the randomized worlds it gains a few corners within 1.6 km, costs
# some where the vegetation index's runway is unmarked, and takes 8 to 67 ms a
# 1280x1024 frame on average instead of 4 to 11 (docs/detector.md, "A grey-level
# path the markings confirm"). The LFBO world's detections are the same. Use
# with --params.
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
channel: 2
noise_blur_per_dn: 0.4
canny_median_factor: 4
