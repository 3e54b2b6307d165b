# Grid of `scripts/detector_campaign.sh` (hybridnav tune --grid): every
# combination is tried on the tuning sequence (14L), the best feasible one
# (gross <= 0.5 %, RMS and p95 below 4 km <= 0.7 and 1.5 px) by detection
# rate is kept.
# Centred on the values the first campaign chose (now the built-in defaults),
# plus how far along a line edge-point errors are correlated, which sets the
# relative weight of short lines (a far end seen from the runway) and long ones,
# and lighter blurs (0.4 px) for the detection and for the edge points'
# profiles alone (refine_blur_sigma_px; -1: the detection's): seen from the
# runway, the grass beyond the far end is a band of 1-3 px under the grey town
# or sky, whose two edges, blurred together, push the far end's gradient peak
# towards the pavement. With the partial-area estimators (the MSAA campaign's
# base parameters) the roll-out far corners are located, and the sigma gate
# may drop the worst-conditioned ones (2-3 km, edges 3-9 deg off the rows).
# On 14L 0.9 and 1 now tie exactly (no corner between them), and tune keeps
# the base value on exact ties (1, the built-in default); an earlier 14L
# roll-out, before the far end's pavement share stopped at the grass band,
# needed 0.75 (86.6 % detection at RMS 0.64 px below 4 km; 1: 89.9 % at 0.71).
max_pavement_level: [20, 30]
blur_sigma_px: [0.4, 0.8, 1.2]
profile_half_px: [3, 4]
error_correlation_px: [1, 6, 15]
refine_blur_sigma_px: [-1, 0.4]
covariance_scale: [0.5, 1, 2, 4]
max_sigma_px: [0.75, 0.9, 1]
