# Full resolution of the studies beyond the paper, an overlay on config/config.yaml:
#
#   snakemake -j2 --configfile config/config.yaml config/full.yaml
#
# Only the keys below change; every other value is that of config/config.yaml.
studies:
  wind_direction:
    cases:
      fp2_mz2_30: {directions: {start: 0.0, stop: 360.0, step: 5.0, unit: deg},
                   speed: {lower: 0.0, upper: 120.0, tolerance: 0.01, band_tolerance: 0.01, unit: m s-1}}
      fp2_mzz2_m25: {directions: {start: 0.0, stop: 360.0, step: 5.0, unit: deg},
                     speed: {lower: 0.0, upper: 120.0, tolerance: 0.01, band_tolerance: 0.01, unit: m s-1}}
  stability_factors:
    cases:
      fp1_density: {sweep: {parameter: density, start: 1.2, stop: 0.1, step: 0.002, unit: kg m-3}}
  boundary:
    cases:
      mz2_vs_wy: {vary: {parameter: wy2, start: 0.0, stop: 60.0, step: 2.0, unit: m s-1}}
      mz2_vs_wz: {vary: {parameter: wz2, start: 0.0, stop: 60.0, step: 2.0, unit: m s-1}}
      mzz2_vs_wy: {vary: {parameter: wy2, start: 0.0, stop: 60.0, step: 2.0, unit: m s-1}}
      mzz2_vs_wz: {vary: {parameter: wz2, start: 0.0, stop: 60.0, step: 2.0, unit: m s-1}}
      plane_wy60: {vary: {parameter: cm_alpha3, start: 0.0, stop: 30.0, step: 1.0, unit: rad-3}}
      plane_wz60: {vary: {parameter: cm_alpha3, start: 0.0, stop: 30.0, step: 1.0, unit: rad-3}}
  disturbance:
    cases:
      fp1_density: {phases: 16,
                    vary: {parameter: density, start: 0.28, stop: 0.298, step: 0.001, unit: kg m-3}}
      fp2_wy_mz2_30: {phases: 16, vary: {parameter: wy2, start: 0.0, stop: 50.0, step: 2.0, unit: m s-1}}
      fp2_wy_mzz2_m25: {phases: 16, vary: {parameter: wy2, start: 0.0, stop: 50.0, step: 2.0, unit: m s-1}}
  # 381 trajectories per point (Wilson 95 % intervals at most 0.1 wide), brackets of
  # 0.01 m/s, six intensities (none to twice severe at 13 km), in 8 chunk jobs per case:
  # about 1.2e5 runs of 14 s, some minutes of CPU (`snakemake --workflow-profile
  # profiles/slurm` spreads the chunks over a cluster).
  monte_carlo:
    target_width: 0.1
    chunks: 8
    mean_wind: {start: 0.0, stop: 60.0, step: 0.25, unit: m s-1}
    search: {lower: 0.0, upper: 120.0, tolerance: 0.01, unit: m s-1}
    cases:
      fp2_mz2_30: {sigma: {values: [0.0, moderate, 2.5, severe, 7.0, 9.3], unit: m s-1}}
      fp2_mzz2_m25: {sigma: {values: [0.0, moderate, 2.5, severe, 7.0, 9.3], unit: m s-1}}
