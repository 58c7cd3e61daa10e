#include "cli/common_flags.h"

DEFINE_string(plots, "", "Plot log CSV (SPEC §5.1).");
DEFINE_string(sensors, "", "Sensors JSON (SPEC §5.2): noise, prior, fixed biases.");
DEFINE_string(report, "", "Calibration/observability report JSON (SPEC §5.4): written by calibrate and observe, read by compare.");
DEFINE_string(problem, "", "Problem JSON (SPEC §5.3), e.g. problems/chen2012.json.");
DEFINE_string(model, "rotation", "Measurement model: rotation (exact) or abcm (the paper's ABCM).");
DEFINE_string(abcm_linearization, "estimate",
              "--model abcm: where the ABCM's attitude conversion is linearised: estimate (about the current "
              "estimate, iterated to the fixed point: exact there) or zero (the paper's, about zero attitude "
              "bias: its first-order error stays in the estimate; the report's model_error measures it).");
DEFINE_string(out, "", "Output folder (simulate: the run folder; montecarlo: the study folder).");
DEFINE_int32(threads, 2, "Threads (Ceres' in calibrate/observe; parallel runs in montecarlo).");
DEFINE_string(history, "", "Filter history CSV (SPEC §5.6): written by filter ('-' for stdout), read by compare.");
DEFINE_string(radar, "", "Radars' ASTERIX sources, ID=SAC/SIC comma-separated (decimal), e.g. R1=25/1,R2=25/2 (SPEC §7).");
DEFINE_double(earth_radius_factor, 4.0 / 3.0, "k of the 4/3-earth height model, R' = k * 6371000 m (SPEC §7).");
DEFINE_string(html, "",
              "calibrate, render: write the report as one self-contained HTML page with figures (residuals before and "
              "after correction, geometry, observability, fit, stability) to this file (needs python3-matplotlib).");
