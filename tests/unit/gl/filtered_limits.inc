// scene, sampling, FLIP mean bound, beauty outlier-fraction bound: the 160x90 figures of
// docs/gpu-agreement.md (FLIP x 1.5, outliers + 3 points, at most 0.995). perMap is aniso16
// in every shipped scene (same figures), so it is not run twice.
{"dunes", "trilinear", 0.018, 0.646}, // measured 0.0114, 61.64 %
{"dunes", "aniso16", 0.092, 0.947}, // measured 0.0607, 91.69 %
{"snow", "trilinear", 0.014, 0.623}, // measured 0.0092, 59.34 %
{"snow", "aniso16", 0.087, 0.991}, // measured 0.0576, 96.08 %
{"night", "trilinear", 0.020, 0.532}, // measured 0.0129, 50.19 %
{"night", "aniso16", 0.090, 0.906}, // measured 0.0600, 87.57 %
{"all-layers", "trilinear", 0.024, 0.885}, // measured 0.0154, 85.45 %
{"all-layers", "aniso16", 0.095, 0.995}, // measured 0.0629, 97.24 %
{"pillar", "trilinear", 0.010, 0.658}, // measured 0.0065, 62.76 %
{"pillar", "aniso16", 0.047, 0.972}, // measured 0.0313, 94.17 %
