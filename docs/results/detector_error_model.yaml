# Corner error model fitted by scripts/corner_error_model.py to 6589 detections
# of results/end_to_end/images/video.csv
# (frame period 0.100 s; on the ground from 350.067 s: 780 of them).
# Per range bin: the detector's reported sigma (reported_px, the same information
# as its reported variances: 1 / sqrt(mean(1 / variance))), the error's sigma
# (sigma_px: that times the RMS of the error over the reported sigma), the
# left-right correlation of the normalised errors; counts in n.
range_edges_m: [1000, 2000, 4000, 8000]
air:
  near:
    along:
      sigma_px: [0.1800, 0.1649, 0.1417, 0.1342, 0.2368]
      reported_px: [0.1719, 0.1621, 0.1862, 0.2230, 0.2470]
      pair_correlation: [-0.922, -0.947, -0.901, -0.791, -0.624]
      components: [{fraction: 0.508, tau_s: 0.666}, {fraction: 0.339, tau_s: 3.096}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.78, 0.2 s 0.68, 0.3 s 0.62, 0.5 s 0.53, 0.7 s 0.45, 1 s 0.36, 1.5 s 0.26, 2 s 0.20, 3 s 0.13, 5 s 0.08, 7 s 0.05, 10 s -0.02
    across:
      sigma_px: [0.0384, 0.0622, 0.0427, 0.0347, 0.0474]
      reported_px: [0.0402, 0.0636, 0.0806, 0.1146, 0.1445]
      pair_correlation: [0.431, 0.915, 0.771, 0.621, -0.355]
      components: [{fraction: 0.398, tau_s: 0.186}, {fraction: 0.555, tau_s: 9.244}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.78, 0.2 s 0.67, 0.3 s 0.61, 0.5 s 0.55, 0.7 s 0.52, 1 s 0.50, 1.5 s 0.47, 2 s 0.42, 3 s 0.39, 5 s 0.37, 7 s 0.25, 10 s 0.19
  far:
    along:
      sigma_px: [0.2754, 0.2754, 0.2754, 0.1623, 0.1486]
      reported_px: [0.2978, 0.2978, 0.2978, 0.2275, 0.2539]
      pair_correlation: [-0.602, -0.602, -0.602, -0.739, -0.892]
      components: [{fraction: 0.642, tau_s: 0.321}, {fraction: 0.205, tau_s: 0.500}]
      # n per bin: 0, 0, 305, 1150, 1510; autocorrelation 0.1 s 0.65, 0.2 s 0.47, 0.3 s 0.35, 0.5 s 0.21, 0.7 s 0.14, 1 s 0.09, 1.5 s -0.01, 2 s -0.07, 3 s -0.12, 5 s 0.03, 7 s 0.08, 10 s -0.01
    across:
      sigma_px: [0.0188, 0.0188, 0.0188, 0.0285, 0.0369]
      reported_px: [0.0197, 0.0197, 0.0197, 0.0735, 0.1271]
      pair_correlation: [0.434, 0.434, 0.434, 0.282, 0.144]
      components: [{fraction: 0.430, tau_s: 0.186}, {fraction: 0.416, tau_s: 13.312}]
      # n per bin: 0, 0, 305, 1150, 1510; autocorrelation 0.1 s 0.66, 0.2 s 0.56, 0.3 s 0.49, 0.5 s 0.42, 0.7 s 0.40, 1 s 0.37, 1.5 s 0.39, 2 s 0.35, 3 s 0.34, 5 s 0.31, 7 s 0.26, 10 s 0.17
ground:
  near:
    along:
      # not seen in this phase: the air's figures
      sigma_px: [0.1800, 0.1649, 0.1417, 0.1342, 0.2368]
      reported_px: [0.1719, 0.1621, 0.1862, 0.2230, 0.2470]
      pair_correlation: [-0.922, -0.947, -0.901, -0.791, -0.624]
      components: [{fraction: 0.508, tau_s: 0.666}, {fraction: 0.339, tau_s: 3.096}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.78, 0.2 s 0.68, 0.3 s 0.62, 0.5 s 0.53, 0.7 s 0.45, 1 s 0.36, 1.5 s 0.26, 2 s 0.20, 3 s 0.13, 5 s 0.08, 7 s 0.05, 10 s -0.02
    across:
      # not seen in this phase: the air's figures
      sigma_px: [0.0384, 0.0622, 0.0427, 0.0347, 0.0474]
      reported_px: [0.0402, 0.0636, 0.0806, 0.1146, 0.1445]
      pair_correlation: [0.431, 0.915, 0.771, 0.621, -0.355]
      components: [{fraction: 0.398, tau_s: 0.186}, {fraction: 0.555, tau_s: 9.244}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.78, 0.2 s 0.67, 0.3 s 0.61, 0.5 s 0.55, 0.7 s 0.52, 1 s 0.50, 1.5 s 0.47, 2 s 0.42, 3 s 0.39, 5 s 0.37, 7 s 0.25, 10 s 0.19
  far:
    along:
      sigma_px: [0.6775, 0.6775, 0.7816, 0.7816, 0.7816]
      reported_px: [1.6453, 1.6453, 1.2159, 1.2159, 1.2159]
      pair_correlation: [-0.914, -0.914, -0.206, -0.206, -0.206]
      components: [{fraction: 0.526, tau_s: 1.987}, {fraction: 0.306, tau_s: 2.150}]
      # n per bin: 0, 517, 263, 0, 0; autocorrelation 0.1 s 0.77, 0.2 s 0.73, 0.3 s 0.69, 0.5 s 0.65, 0.7 s 0.61, 1 s 0.54, 1.5 s 0.45, 2 s 0.38, 3 s 0.21, 5 s -0.06, 7 s -0.16, 10 s -0.12
    across:
      sigma_px: [0.0227, 0.0227, 0.0212, 0.0212, 0.0212]
      reported_px: [0.0168, 0.0168, 0.0156, 0.0156, 0.0156]
      pair_correlation: [0.851, 0.851, 0.780, 0.780, 0.780]
      components: [{fraction: 0.236, tau_s: 0.052}, {fraction: 0.601, tau_s: 98.907}]
      # n per bin: 0, 517, 263, 0, 0; autocorrelation 0.1 s 0.63, 0.2 s 0.62, 0.3 s 0.55, 0.5 s 0.59, 0.7 s 0.58, 1 s 0.59, 1.5 s 0.60, 2 s 0.61, 3 s 0.58, 5 s 0.56, 7 s 0.56, 10 s 0.59
