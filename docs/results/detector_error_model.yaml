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
    u:
      sigma_px: [0.0971, 0.0587, 0.0436, 0.0371, 0.0479]
      reported_px: [0.1006, 0.0759, 0.0858, 0.1166, 0.1454]
      pair_correlation: [-0.626, -0.876, -0.743, -0.657, 0.409]
      components: [{fraction: 0.448, tau_s: 0.155}, {fraction: 0.499, tau_s: 9.244}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.73, 0.2 s 0.61, 0.3 s 0.55, 0.5 s 0.49, 0.7 s 0.47, 1 s 0.45, 1.5 s 0.43, 2 s 0.39, 3 s 0.37, 5 s 0.32, 7 s 0.24, 10 s 0.11
    v:
      sigma_px: [0.1600, 0.1664, 0.1414, 0.1333, 0.2372]
      reported_px: [0.1474, 0.1567, 0.1840, 0.2221, 0.2464]
      pair_correlation: [0.951, 0.952, 0.904, 0.789, 0.348]
      components: [{fraction: 0.322, tau_s: 0.462}, {fraction: 0.546, tau_s: 2.150}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.79, 0.2 s 0.70, 0.3 s 0.63, 0.5 s 0.55, 0.7 s 0.47, 1 s 0.38, 1.5 s 0.29, 2 s 0.22, 3 s 0.14, 5 s 0.07, 7 s 0.02, 10 s -0.04
  far:
    u:
      sigma_px: [0.1659, 0.1659, 0.1659, 0.0415, 0.0369]
      reported_px: [0.1755, 0.1755, 0.1755, 0.0900, 0.1288]
      pair_correlation: [-0.598, -0.598, -0.598, -0.521, -0.121]
      components: [{fraction: 0.656, tau_s: 0.129}, {fraction: 0.344, tau_s: 13.312}]
      # n per bin: 0, 0, 305, 1150, 1510; autocorrelation 0.1 s 0.64, 0.2 s 0.50, 0.3 s 0.40, 0.5 s 0.28, 0.7 s 0.28, 1 s 0.34, 1.5 s 0.35, 2 s 0.34, 3 s 0.26, 5 s 0.26, 7 s 0.22, 10 s 0.13
    v:
      sigma_px: [0.1894, 0.1894, 0.1894, 0.1597, 0.1488]
      reported_px: [0.2085, 0.2085, 0.2085, 0.2228, 0.2532]
      pair_correlation: [0.591, 0.591, 0.591, 0.742, 0.840]
      components: [{fraction: 0.333, tau_s: 0.129}, {fraction: 0.609, tau_s: 0.500}]
      # n per bin: 0, 0, 305, 1150, 1510; autocorrelation 0.1 s 0.65, 0.2 s 0.48, 0.3 s 0.36, 0.5 s 0.23, 0.7 s 0.16, 1 s 0.11, 1.5 s -0.00, 2 s -0.06, 3 s -0.12, 5 s 0.02, 7 s 0.07, 10 s 0.01
ground:
  near:
    u:
      # not seen in this phase: the air's figures
      sigma_px: [0.0971, 0.0587, 0.0436, 0.0371, 0.0479]
      reported_px: [0.1006, 0.0759, 0.0858, 0.1166, 0.1454]
      pair_correlation: [-0.626, -0.876, -0.743, -0.657, 0.409]
      components: [{fraction: 0.448, tau_s: 0.155}, {fraction: 0.499, tau_s: 9.244}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.73, 0.2 s 0.61, 0.3 s 0.55, 0.5 s 0.49, 0.7 s 0.47, 1 s 0.45, 1.5 s 0.43, 2 s 0.39, 3 s 0.37, 5 s 0.32, 7 s 0.24, 10 s 0.11
    v:
      # not seen in this phase: the air's figures
      sigma_px: [0.1600, 0.1664, 0.1414, 0.1333, 0.2372]
      reported_px: [0.1474, 0.1567, 0.1840, 0.2221, 0.2464]
      pair_correlation: [0.951, 0.952, 0.904, 0.789, 0.348]
      components: [{fraction: 0.322, tau_s: 0.462}, {fraction: 0.546, tau_s: 2.150}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.79, 0.2 s 0.70, 0.3 s 0.63, 0.5 s 0.55, 0.7 s 0.47, 1 s 0.38, 1.5 s 0.29, 2 s 0.22, 3 s 0.14, 5 s 0.07, 7 s 0.02, 10 s -0.04
  far:
    u:
      sigma_px: [0.6744, 0.6744, 0.7717, 0.7717, 0.7717]
      reported_px: [1.6361, 1.6361, 1.1991, 1.1991, 1.1991]
      pair_correlation: [-0.914, -0.914, -0.208, -0.208, -0.208]
      components: [{fraction: 0.470, tau_s: 1.987}, {fraction: 0.361, tau_s: 2.150}]
      # n per bin: 0, 517, 263, 0, 0; autocorrelation 0.1 s 0.77, 0.2 s 0.73, 0.3 s 0.69, 0.5 s 0.65, 0.7 s 0.61, 1 s 0.54, 1.5 s 0.45, 2 s 0.38, 3 s 0.21, 5 s -0.05, 7 s -0.15, 10 s -0.12
    v:
      sigma_px: [0.0671, 0.0671, 0.1115, 0.1115, 0.1115]
      reported_px: [0.1725, 0.1725, 0.1809, 0.1809, 0.1809]
      pair_correlation: [0.899, 0.899, 0.175, 0.175, 0.175]
      components: [{fraction: 0.486, tau_s: 1.656}, {fraction: 0.374, tau_s: 1.792}]
      # n per bin: 0, 517, 263, 0, 0; autocorrelation 0.1 s 0.78, 0.2 s 0.73, 0.3 s 0.70, 0.5 s 0.64, 0.7 s 0.60, 1 s 0.52, 1.5 s 0.43, 2 s 0.34, 3 s 0.13, 5 s -0.18, 7 s -0.31, 10 s -0.22
