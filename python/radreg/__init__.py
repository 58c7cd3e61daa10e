"""radreg from Python: registration of mobile 3-D radars.

The functions call radreg's C++ library (radreg._core), the code the
``radreg`` command runs: the same validation, the same solve, the same
report. Plots are a pandas DataFrame, a dict of numpy arrays (the SPEC §5.1
columns, any order, extra columns ignored as the CSV reader ignores them;
angles in degrees) or the path of a plot log CSV; sensors a dict in the
SPEC §5.2 shape or the path of a sensors JSON.

    import radreg
    result = radreg.calibrate(plots, sensors)
    result.estimates          # DataFrame: value, std, determined_by per parameter
    result.covariance         # (numpy array, parameter names)
    result.observability      # rank, null and weak directions, explanations
    result.to_json()          # the report `radreg calibrate --report` writes

Errors: radreg.InputError (bad data; the CLI's message, a DataFrame's row
and column instead of file and line) and radreg.UsageError (bad argument).
"""

import io as _io
import json as _json
import os as _os
import tempfile as _tempfile

import numpy as _np
import pandas as _pd

from . import _core
from ._core import InputError, UsageError

__all__ = ["calibrate", "observe", "simulate", "filter", "read_report", "Result", "InputError", "UsageError"]

# The columns of SPEC §5.1 that hold numbers; radar and target hold ids.
NUMBER_COLUMNS = ("time_s", "range_m", "azimuth_deg", "elevation_deg", "lat_deg", "lon_deg", "height_m",
                  "heading_deg", "pitch_deg", "roll_deg")
ID_COLUMNS = ("radar", "target")
REQUIRED_COLUMNS = ("time_s", "radar", "target", "range_m", "azimuth_deg", "elevation_deg", "lat_deg",
                    "lon_deg", "height_m")


def _column(plots, name):
    if isinstance(plots, _pd.DataFrame):
        return plots[name].to_numpy() if name in plots.columns else None
    return _np.asarray(plots[name]) if name in plots else None


def _table(plots, source):
    """The plots as radreg._core takes them: float64 columns (in place when
    they are float64 already; float32 and integers converted), ids coded by
    first appearance (as the CSV reader numbers them)."""
    if not isinstance(plots, (_pd.DataFrame, dict)):
        raise UsageError("plots must be a pandas DataFrame, a dict of numpy arrays or the path of a plot log CSV, "
                         "got " + type(plots).__name__)
    for name in REQUIRED_COLUMNS:
        if _column(plots, name) is None:
            raise InputError(f"{source}: {name}: missing required column")
    table = {}
    for name in NUMBER_COLUMNS:
        a = _column(plots, name)
        if a is None:
            continue
        if a.ndim != 1:
            raise InputError(f"{source}: {name}: must be a 1-D column, got {a.ndim} dimensions")
        if a.dtype.kind == "f" or a.dtype.kind in "iu":
            table[name] = a if a.dtype == _np.float64 else a.astype(_np.float64)
        elif a.dtype.kind == "O" and name in ("heading_deg", "pitch_deg", "roll_deg") and all(v is None for v in a):
            continue  # an all-empty attitude column: stabilised, as an empty CSV column
        else:
            raise InputError(f"{source}: {name}: must hold numbers (a float or integer dtype), got dtype {a.dtype}")
    for name in ID_COLUMNS:
        a = _column(plots, name)
        if a.ndim != 1:
            raise InputError(f"{source}: {name}: must be a 1-D column, got {a.ndim} dimensions")
        if a.dtype.kind == "f":
            raise InputError(f"{source}: {name}: must hold identifiers (str or integers), got dtype {a.dtype}")
        codes, uniques = _pd.factorize(a, sort=False)
        ids = []
        for u in uniques:
            if isinstance(u, str):
                ids.append(u)
            elif isinstance(u, (int, _np.integer)) and not isinstance(u, bool):
                ids.append(str(u))
            else:
                raise InputError(f"{source}: {name}: must hold identifiers (str or integers), got "
                                 f"{type(u).__name__} {u!r}")
        table[name + "_codes"] = codes.astype(_np.int64, copy=False)
        table[name + "_ids"] = ids
    return table


def _plots_arg(plots, source):
    if isinstance(plots, (str, _os.PathLike)):
        return _os.fspath(plots)
    return _table(plots, source)


def _sensors_arg(sensors):
    """(text, is_json): a path, or the JSON text of a dict."""
    if isinstance(sensors, (str, _os.PathLike)):
        return _os.fspath(sensors), False
    if isinstance(sensors, dict):
        return _json.dumps(sensors), True
    raise UsageError("sensors must be a dict in the SPEC §5.2 shape or the path of a sensors JSON, got "
                     + type(sensors).__name__)


def _path_or_none(x, what):
    if x is None:
        return None
    if isinstance(x, (str, _os.PathLike)):
        return _os.fspath(x)
    raise UsageError(f"{what} must be the path of a file, got {type(x).__name__}")


def _run(plots, sensors, observe, kwargs):
    plots_source = kwargs.pop("plots_source", None)
    sensors_source = kwargs.pop("sensors_source", None)
    if plots_source is None:
        plots_source = _os.fspath(plots) if isinstance(plots, (str, _os.PathLike)) else "plots"
    if sensors_source is None:
        sensors_source = _os.fspath(sensors) if isinstance(sensors, (str, _os.PathLike)) else "sensors"
    for key in ("reference", "truth", "limits"):
        kwargs[key] = _path_or_none(kwargs.get(key), key)
    text, is_json = _sensors_arg(sensors)
    settings = dict(kwargs, plots_source=plots_source, sensors_source=sensors_source)
    return _core.calibrate(_plots_arg(plots, plots_source), text, is_json, settings, observe)


def calibrate(plots, sensors, *, model="rotation", formulation="auto", reference=None, loss=None, truth=None,
              limits=None, window_s=None, **options):
    """The batch calibration of `radreg calibrate` on plots and sensors in
    memory (or paths). Keyword arguments are the command's flags without
    the dashes (model, abcm_linearization, formulation, pairwise_geometry,
    reference, loss, loss_scale, truth, limits, window_s, max_iterations,
    threads, trajectory_interval_s, fusion_center "lat,lon,h",
    estimate_common_clock_offset, allow_radars_without_plots,
    abcm_max_elevation_deg); plots_source / sensors_source name the inputs
    in messages and in the report. Returns a Result."""
    kwargs = dict(options, model=model, formulation=formulation, reference=reference, loss=loss, truth=truth,
                  limits=limits, window_s=window_s)
    return Result(_run(plots, sensors, False, kwargs))


def observe(plots, sensors, *, at=None, model="rotation", formulation="auto", **options):
    """The observability report of `radreg observe` without solving: at the
    prior mean, or at the biases of the truth file `at`. Returns a Result
    (no estimates)."""
    kwargs = dict(options, model=model, formulation=formulation, truth=at)
    return Result(_run(plots, sensors, True, kwargs))


class Result:
    """What calibrate/observe computed. The properties are read from the
    report (SPEC §5.4), the one the command writes."""

    def __init__(self, run):
        self._run = run
        self._text = run.report_json()
        self.report = _json.loads(self._text)

    def to_json(self):
        """The SPEC §5.4 report, the text `radreg calibrate --report` writes."""
        return self._text

    def write_report(self, path):
        self._run.write_report(_os.fspath(path))

    @property
    def converged(self):
        return self._run.converged

    @property
    def estimates(self):
        """DataFrame indexed by parameter: value, std (NaN where nothing
        determines it), determined_by."""
        est = self.report.get("estimates", {})
        rows = [{"parameter": name, "value": e.get("value"),
                 "std": _np.nan if e.get("std") is None else e["std"],
                 "determined_by": e.get("determined_by")} for name, e in est.items()]
        return _pd.DataFrame(rows, columns=["parameter", "value", "std", "determined_by"]).set_index("parameter")

    @property
    def derived(self):
        d = self.report.get("derived", {})
        rows = [{"quantity": k, "value": v.get("value"), "std": _np.nan if v.get("std") is None else v["std"]}
                for k, v in d.items()]
        return _pd.DataFrame(rows, columns=["quantity", "value", "std"]).set_index("quantity")

    @property
    def covariance(self):
        """(matrix, parameter names); None entries of the report (what
        nothing determines) are NaN."""
        names = list(self.report.get("parameters", []))
        cov = self.report.get("covariance")
        if cov is None:
            return None, names
        m = _np.array([[_np.nan if x is None else x for x in row] for row in cov], dtype=_np.float64)
        return m, names

    @property
    def observability(self):
        """The report's observability: parameters, rank, singular values,
        null_space and weak directions, each with its explanation."""
        return self.report.get("observability", {})

    def table(self):
        """The estimate table `radreg calibrate` prints."""
        return self._run.table()

    def observability_summary(self):
        return self._run.observability_summary()

    def rectified(self, plots=None):
        """The calibrated plots with the estimated biases removed (the
        columns of `radreg calibrate --rectified`): of the plots calibrated
        (plots omitted), or of other plots of the same radars."""
        arg = None if plots is None else _plots_arg(plots, "plots")
        return _pd.DataFrame(self._run.rectified(arg, "plots"))


def read_report(path):
    """A report JSON (SPEC §5.4) as a dict."""
    with open(path, encoding="utf-8") as f:
        return _json.load(f)


def _read_plots_csv(path):
    # round_trip: the CSV's shortest round-trip numbers read back exactly.
    return _pd.read_csv(path, comment="#", float_precision="round_trip",
                        dtype={"radar": str, "target": str})


def read_plots(path):
    """A plot log CSV (SPEC §5.1) as a DataFrame, every number exactly as
    written."""
    return _read_plots_csv(path)


def simulate(problem, run=0, *, measurement_noise=True, process_noise=True):
    """Run `run` of a problem (a path, or a dict in the SPEC §5.3 shape), as
    `radreg simulate` writes it: a dict of the run folder's contents —
    plots (DataFrame), sensors (dict), truth (dict), truth_targets
    (DataFrame) and, for a problem with reference targets, reference
    (DataFrame)."""
    if isinstance(problem, dict):
        text, is_json = _json.dumps(problem), True
    elif isinstance(problem, (str, _os.PathLike)):
        text, is_json = _os.fspath(problem), False
    else:
        raise UsageError("problem must be a dict in the SPEC §5.3 shape or the path of a problem JSON")
    with _tempfile.TemporaryDirectory(prefix="radreg_simulate_") as d:
        out = _os.path.join(d, "run")
        _core.simulate_into(text, is_json, int(run), bool(measurement_noise), bool(process_noise), out)
        folder = {"plots": _read_plots_csv(_os.path.join(out, "plots.csv"))}
        with open(_os.path.join(out, "sensors.json"), encoding="utf-8") as f:
            folder["sensors"] = _json.load(f)
        with open(_os.path.join(out, "truth.json"), encoding="utf-8") as f:
            folder["truth"] = _json.load(f)
        folder["truth_targets"] = _pd.read_csv(_os.path.join(out, "truth_targets.csv"), comment="#",
                                               float_precision="round_trip", dtype={"target": str})
        if _os.path.exists(_os.path.join(out, "reference.csv")):
            folder["reference"] = _pd.read_csv(_os.path.join(out, "reference.csv"), comment="#",
                                               float_precision="round_trip", dtype={"target": str})
    return folder


def filter(method, plots, sensors, *, geometry="fused", plots_source=None, sensors_source=None):  # noqa: A001
    """A recursive estimator of `radreg filter` (method: abcm-srukf,
    aam-srukf, aam-kf, abcm-kf, obem-kf): the history of SPEC §5.6 as a
    DataFrame."""
    if plots_source is None:
        plots_source = _os.fspath(plots) if isinstance(plots, (str, _os.PathLike)) else "plots"
    if sensors_source is None:
        sensors_source = _os.fspath(sensors) if isinstance(sensors, (str, _os.PathLike)) else "sensors"
    text, is_json = _sensors_arg(sensors)
    csv = _core.filter(_plots_arg(plots, plots_source), text, is_json, plots_source, sensors_source, method,
                       geometry)
    return _pd.read_csv(_io.StringIO(csv), float_precision="round_trip")
