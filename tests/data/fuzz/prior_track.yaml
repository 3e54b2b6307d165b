# Seed of the fuzz_prior corpus (scripts/fuzz.sh): a detect --prior file.
corners:
  - {corner: near_left, u_px: 612.3, v_px: 540.1, sigma_px: 3}
  - {corner: near_right, u_px: 668.0, v_px: 540.4, sigma_px: 3}
  - {corner: far_left, u_px: 636.2, v_px: 503.9, cov_px2: [[4, 1], [1, 9]]}
  - {corner: far_right, u_px: 645.5, v_px: 503.8, sigma_px: 2.5}
