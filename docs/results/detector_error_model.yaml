# Corner error model fitted by scripts/corner_error_model.py to 6589 detections
# of results/end_to_end/images/video.csv
# (frame period 0.100 s; on the ground from 350.067 s: 780 of them).
# Per range bin: the error's mean (mean_px: along towards the far end, across
# outward), the detector's reported sigma (reported_px, the same information
# as its reported variances: 1 / sqrt(mean(1 / variance))), the error's sigma
# about its mean (sigma_px: that times the RMS of the error over the reported
# sigma), the left-right correlation of the normalised errors; counts in n.
range_edges_m: [1000, 2000, 4000, 8000]
air:
  near:
    along:
      mean_px: [-0.0515, -0.0482, -0.0181, -0.0086, -0.0829]
      sigma_px: [0.1724, 0.1573, 0.1404, 0.1347, 0.2201]
      reported_px: [0.1719, 0.1621, 0.1862, 0.2230, 0.2470]
      pair_correlation: [-0.915, -0.941, -0.899, -0.792, -0.581]
      components: [{fraction: 0.183, tau_s: 0.186}, {fraction: 0.709, tau_s: 1.244}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.76, 0.2 s 0.66, 0.3 s 0.59, 0.5 s 0.50, 0.7 s 0.41, 1 s 0.31, 1.5 s 0.21, 2 s 0.14, 3 s 0.07, 5 s 0.01, 7 s -0.01, 10 s -0.08
    across:
      mean_px: [-0.0300, -0.0580, -0.0232, +0.0071, -0.0147]
      sigma_px: [0.0435, 0.0221, 0.0324, 0.0351, 0.0458]
      reported_px: [0.0402, 0.0636, 0.0806, 0.1146, 0.1445]
      pair_correlation: [0.536, 0.358, 0.576, 0.633, -0.404]
      components: [{fraction: 0.477, tau_s: 0.129}, {fraction: 0.479, tau_s: 3.715}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.69, 0.2 s 0.55, 0.3 s 0.48, 0.5 s 0.41, 0.7 s 0.40, 1 s 0.37, 1.5 s 0.34, 2 s 0.28, 3 s 0.23, 5 s 0.19, 7 s 0.04, 10 s -0.03
  far:
    along:
      mean_px: [+0.2177, +0.2177, +0.2177, +0.0308, +0.0283]
      sigma_px: [0.3173, 0.3173, 0.3173, 0.1596, 0.1470]
      reported_px: [0.2978, 0.2978, 0.2978, 0.2275, 0.2539]
      pair_correlation: [-0.701, -0.701, -0.701, -0.730, -0.894]
      components: [{fraction: 0.702, tau_s: 0.321}, {fraction: 0.168, tau_s: 0.500}]
      # n per bin: 0, 0, 305, 1150, 1510; autocorrelation 0.1 s 0.66, 0.2 s 0.48, 0.3 s 0.36, 0.5 s 0.21, 0.7 s 0.13, 1 s 0.08, 1.5 s -0.02, 2 s -0.07, 3 s -0.13, 5 s 0.01, 7 s 0.06, 10 s -0.05
    across:
      mean_px: [-0.0193, -0.0193, -0.0193, +0.0005, +0.0183]
      sigma_px: [0.0171, 0.0171, 0.0171, 0.0286, 0.0336]
      reported_px: [0.0197, 0.0197, 0.0197, 0.0735, 0.1271]
      pair_correlation: [0.220, 0.220, 0.220, 0.286, -0.023]
      components: [{fraction: 0.469, tau_s: 0.186}, {fraction: 0.373, tau_s: 6.420}]
      # n per bin: 0, 0, 305, 1150, 1510; autocorrelation 0.1 s 0.64, 0.2 s 0.52, 0.3 s 0.45, 0.5 s 0.37, 0.7 s 0.33, 1 s 0.30, 1.5 s 0.32, 2 s 0.27, 3 s 0.25, 5 s 0.21, 7 s 0.14, 10 s 0.02
ground:
  near:
    along:
      # not seen in this phase: the air's figures
      mean_px: [-0.0515, -0.0482, -0.0181, -0.0086, -0.0829]
      sigma_px: [0.1724, 0.1573, 0.1404, 0.1347, 0.2201]
      reported_px: [0.1719, 0.1621, 0.1862, 0.2230, 0.2470]
      pair_correlation: [-0.915, -0.941, -0.899, -0.792, -0.581]
      components: [{fraction: 0.183, tau_s: 0.186}, {fraction: 0.709, tau_s: 1.244}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.76, 0.2 s 0.66, 0.3 s 0.59, 0.5 s 0.50, 0.7 s 0.41, 1 s 0.31, 1.5 s 0.21, 2 s 0.14, 3 s 0.07, 5 s 0.01, 7 s -0.01, 10 s -0.08
    across:
      # not seen in this phase: the air's figures
      mean_px: [-0.0300, -0.0580, -0.0232, +0.0071, -0.0147]
      sigma_px: [0.0435, 0.0221, 0.0324, 0.0351, 0.0458]
      reported_px: [0.0402, 0.0636, 0.0806, 0.1146, 0.1445]
      pair_correlation: [0.536, 0.358, 0.576, 0.633, -0.404]
      components: [{fraction: 0.477, tau_s: 0.129}, {fraction: 0.479, tau_s: 3.715}]
      # n per bin: 272, 288, 574, 1142, 568; autocorrelation 0.1 s 0.69, 0.2 s 0.55, 0.3 s 0.48, 0.5 s 0.41, 0.7 s 0.40, 1 s 0.37, 1.5 s 0.34, 2 s 0.28, 3 s 0.23, 5 s 0.19, 7 s 0.04, 10 s -0.03
  far:
    along:
      mean_px: [+0.2774, +0.2774, +0.2823, +0.2823, +0.2823]
      sigma_px: [0.6340, 0.6340, 0.7440, 0.7440, 0.7440]
      reported_px: [1.6453, 1.6453, 1.2159, 1.2159, 1.2159]
      pair_correlation: [-0.907, -0.907, -0.149, -0.149, -0.149]
      components: [{fraction: 0.556, tau_s: 1.656}, {fraction: 0.264, tau_s: 1.792}]
      # n per bin: 0, 517, 263, 0, 0; autocorrelation 0.1 s 0.74, 0.2 s 0.70, 0.3 s 0.66, 0.5 s 0.61, 0.7 s 0.58, 1 s 0.50, 1.5 s 0.40, 2 s 0.32, 3 s 0.12, 5 s -0.17, 7 s -0.28, 10 s -0.20
    across:
      mean_px: [-0.0163, -0.0163, -0.0162, -0.0162, -0.0162]
      sigma_px: [0.0161, 0.0161, 0.0140, 0.0140, 0.0140]
      reported_px: [0.0168, 0.0168, 0.0156, 0.0156, 0.0156]
      pair_correlation: [0.678, 0.678, 0.440, 0.440, 0.440]
      components: [{fraction: 0.336, tau_s: 0.075}, {fraction: 0.139, tau_s: 11.093}]
      # n per bin: 0, 517, 263, 0, 0; autocorrelation 0.1 s 0.22, 0.2 s 0.21, 0.3 s 0.04, 0.5 s 0.15, 0.7 s 0.11, 1 s 0.15, 1.5 s 0.13, 2 s 0.18, 3 s 0.10, 5 s 0.09, 7 s 0.02, 10 s 0.09
