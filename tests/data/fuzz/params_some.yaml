# Seed of the fuzz_params corpus (scripts/fuzz.sh): a few detector parameters.
channel: 1
blur_sigma_px: 0.8
binarize: 1
polygon_epsilon_px: 1.5
closing_px: 2
max_sigma_px: 0.9
covariance_scale: 1
