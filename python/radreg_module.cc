// radreg._core: the C++ side of the Python module (python/radreg/ is the
// pure-Python side: DataFrames in and out). Every function here calls the
// library code the command line calls (cli/calibrate.h RunCalibration,
// io/plot_log.h, io/plot_columns.h, io/sensors_io.h, sim/simulator.h,
// report/report.h); nothing is computed twice. InputError and UsageError
// become radreg.InputError and radreg.UsageError with the same message; the
// GIL is released while the library works.
#include <chrono>
#include <cstdint>
#include <ctime>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "cli/calibrate.h"
#include "cli/command.h"
#include "cli/filter.h"
#include "util/input_error.h"
#include "io/plot_columns.h"
#include "io/plot_log.h"
#include "io/sensors_io.h"
#include "io/history.h"
#include "report/report.h"
#include "sim/simulator.h"

namespace py = pybind11;

namespace radreg {
namespace {

// A float64 1-D array, viewed in place (the caller converts other dtypes).
using DoubleArray = py::array_t<double, py::array::forcecast>;

// The plots and sensors of one call, and what was computed from them.
struct PyRun {
  PlotLog log;
  Sensors sensors;
  CalibrationRun run;
};

NumberColumn View(const py::dict& columns, const char* name, std::vector<DoubleArray>* keep, size_t* rows,
                  const std::string& source) {
  if (!columns.contains(name)) return {};
  py::object o = columns[name];
  py::array a = py::reinterpret_borrow<py::array>(o);
  if (a.dtype().kind() != 'f' || a.itemsize() != 8)
    throw InputError(RowErrorMessage(source, -1, name, "must be float64 here (got dtype " +
                                                           std::string(py::str(a.dtype())) + ")"));
  if (a.ndim() != 1) throw InputError(RowErrorMessage(source, -1, name, "must be a 1-D column"));
  DoubleArray d = py::reinterpret_borrow<DoubleArray>(a);
  keep->push_back(d);
  if (*rows == static_cast<size_t>(-1)) *rows = static_cast<size_t>(d.shape(0));
  if (static_cast<size_t>(d.shape(0)) != *rows)
    throw InputError(RowErrorMessage(source, -1, name,
                                     std::to_string(d.shape(0)) + " rows, the other columns " + std::to_string(*rows)));
  return {d.data(), static_cast<std::ptrdiff_t>(d.strides(0) / static_cast<py::ssize_t>(sizeof(double)))};
}

// The table of a dict {column: float64 array, radar_codes/target_codes:
// int64 array, radar_ids/target_ids: list of str} (python/radreg/_frames.py
// makes it from a DataFrame or a dict of arrays).
PlotTable Table(const py::dict& columns, const std::string& source, std::vector<DoubleArray>* keep,
                std::vector<py::array_t<int64_t>>* keep_codes) {
  PlotTable t;
  t.source = source;
  size_t rows = static_cast<size_t>(-1);
  t.time_s = View(columns, "time_s", keep, &rows, source);
  t.range_m = View(columns, "range_m", keep, &rows, source);
  t.azimuth_deg = View(columns, "azimuth_deg", keep, &rows, source);
  t.elevation_deg = View(columns, "elevation_deg", keep, &rows, source);
  t.lat_deg = View(columns, "lat_deg", keep, &rows, source);
  t.lon_deg = View(columns, "lon_deg", keep, &rows, source);
  t.height_m = View(columns, "height_m", keep, &rows, source);
  t.attitude[0] = View(columns, "heading_deg", keep, &rows, source);
  t.attitude[1] = View(columns, "pitch_deg", keep, &rows, source);
  t.attitude[2] = View(columns, "roll_deg", keep, &rows, source);
  for (const char* which : {"radar", "target"}) {
    const std::string codes = std::string(which) + "_codes";
    if (!columns.contains(codes.c_str())) continue;
    auto c = py::array_t<int64_t, py::array::forcecast>::ensure(columns[codes.c_str()]);
    if (!c || c.ndim() != 1) throw InputError(RowErrorMessage(source, -1, which, "codes must be a 1-D int64 array"));
    keep_codes->push_back(c);
    if (rows == static_cast<size_t>(-1)) rows = static_cast<size_t>(c.shape(0));
    if (static_cast<size_t>(c.shape(0)) != rows)
      throw InputError(RowErrorMessage(source, -1, which,
                                       std::to_string(c.shape(0)) + " rows, the other columns " + std::to_string(rows)));
    IdColumn& id = std::string(which) == "radar" ? t.radar : t.target;
    id.codes = c.data();
    id.stride = static_cast<std::ptrdiff_t>(c.strides(0) / static_cast<py::ssize_t>(sizeof(int64_t)));
    id.ids = columns[(std::string(which) + "_ids").c_str()].cast<std::vector<std::string>>();
  }
  t.rows = rows == static_cast<size_t>(-1) ? 0 : rows;
  return t;
}

PlotLog PlotsFrom(const py::object& plots, const std::string& source) {
  if (py::isinstance<py::str>(plots)) {
    const std::string path = plots.cast<std::string>();
    py::gil_scoped_release release;
    return ReadPlotLog(path);
  }
  std::vector<DoubleArray> keep;
  std::vector<py::array_t<int64_t>> keep_codes;
  const PlotTable table = Table(plots.cast<py::dict>(), source, &keep, &keep_codes);
  py::gil_scoped_release release;  // the arrays are kept alive by keep / keep_codes
  return PlotLogFromTable(table);
}

// sensors: a path (str) or the JSON text of a §5.2 object (is_json).
Sensors SensorsFrom(const std::string& sensors, bool is_json, const std::string& source) {
  if (!is_json) return ReadSensors(sensors);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(sensors);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(InputErrorMessage(source, 0, "", std::string("not JSON: ") + e.what()));
  }
  return SensorsFromJson(j, source);
}

CalibrateSettings SettingsFrom(const py::dict& d) {
  CalibrateSettings s;
  for (const auto& [key, value] : d) {
    const std::string k = key.cast<std::string>();
    if (value.is_none()) continue;
    if (k == "plots_source") s.plots = value.cast<std::string>();
    else if (k == "sensors_source") s.sensors = value.cast<std::string>();
    else if (k == "truth") s.truth = value.cast<std::string>();
    else if (k == "reference") s.reference = value.cast<std::string>();
    else if (k == "limits") s.limits = value.cast<std::string>();
    else if (k == "model") s.model = value.cast<std::string>();
    else if (k == "abcm_linearization") s.abcm_linearization = value.cast<std::string>();
    else if (k == "formulation") s.formulation = value.cast<std::string>();
    else if (k == "pairwise_geometry") s.pairwise_geometry = value.cast<std::string>();
    else if (k == "loss") s.loss = value.cast<std::string>();
    else if (k == "fusion_center") s.fusion_center = value.cast<std::string>();
    else if (k == "window_s") s.window_s = value.cast<double>();
    else if (k == "trajectory_interval_s") s.trajectory_interval_s = value.cast<double>();
    else if (k == "loss_scale") s.loss_scale = value.cast<double>();
    else if (k == "abcm_max_elevation_deg") s.abcm_max_elevation_deg = value.cast<double>();
    else if (k == "estimate_common_clock_offset") s.estimate_common_clock_offset = value.cast<bool>();
    else if (k == "allow_radars_without_plots") s.allow_radars_without_plots = value.cast<bool>();
    else if (k == "max_iterations") s.max_iterations = value.cast<int>();
    else if (k == "threads") s.threads = value.cast<int>();
    else if (k == "ml_cross_check") s.ml_cross_check = value.cast<bool>();
    else throw UsageError("unknown argument '" + k + "'");
  }
  return s;
}

std::shared_ptr<PyRun> Calibrate(const py::object& plots, const std::string& sensors, bool sensors_is_json,
                                 const py::dict& settings, bool observe) {
  const CalibrateSettings s = SettingsFrom(settings);
  const CalibrateOptions options = CalibrateOptionsFrom(s, observe);
  options.CheckValues();
  auto out = std::make_shared<PyRun>();
  out->log = PlotsFrom(plots, s.plots);
  {
    py::gil_scoped_release release;
    out->sensors = SensorsFrom(sensors, sensors_is_json, s.sensors);
    out->run = RunCalibration(options, out->log, out->sensors);
  }
  return out;
}

// The rectified plots (report/report.h RectifiedPlots) as columns.
py::dict RectifiedColumns(const PyRun& r, const PlotLog& log, const CalibrationData& data) {
  std::vector<RectifiedPlot> rows;
  {
    py::gil_scoped_release release;
    rows = RectifiedPlots(log, data, r.run.result);
  }
  const size_t n = rows.size();
  py::array_t<double> time(n), range(n), az(n), el(n), lat(n), lon(n), h(n), x(n), y(n), z(n);
  py::list radar, target;
  for (size_t i = 0; i < n; ++i) {
    const RectifiedPlot& q = rows[i];
    const Plot& p = log.plots[q.plot];
    time.mutable_at(i) = p.time_s;
    range.mutable_at(i) = q.range_m;
    az.mutable_at(i) = q.azimuth_deg;
    el.mutable_at(i) = q.elevation_deg;
    lat.mutable_at(i) = p.radar_position.lat_deg;
    lon.mutable_at(i) = p.radar_position.lon_deg;
    h.mutable_at(i) = p.radar_position.height_m;
    x.mutable_at(i) = q.ecef.x();
    y.mutable_at(i) = q.ecef.y();
    z.mutable_at(i) = q.ecef.z();
    radar.append(data.radar_ids[static_cast<size_t>(q.radar)]);
    target.append(log.target_ids[static_cast<size_t>(p.target)]);
  }
  py::dict d;
  d["time_s"] = time;
  d["radar"] = radar;
  d["target"] = target;
  d["range_m"] = range;
  d["azimuth_deg"] = az;
  d["elevation_deg"] = el;
  d["lat_deg"] = lat;
  d["lon_deg"] = lon;
  d["height_m"] = h;
  d["x_ecef_m"] = x;
  d["y_ecef_m"] = y;
  d["z_ecef_m"] = z;
  return d;
}

// The rectified plots of the calibration's own plots, or of other plots of
// the same radars (plots: a path or columns).
py::dict Rectified(const PyRun& r, const py::object& plots, const std::string& source) {
  if (!r.run.result.solved) throw UsageError("rectified(): an observe result has no estimates");
  if (plots.is_none()) return RectifiedColumns(r, r.log, r.run.data);
  const PlotLog log = PlotsFrom(plots, source);
  CalibrationData data;
  {
    py::gil_scoped_release release;
    data = PrepareCalibrationData(log, r.sensors);
  }
  if (data.radar_ids != r.run.data.radar_ids) {
    std::string have, want;
    for (const std::string& id : data.radar_ids) have += (have.empty() ? "" : ", ") + id;
    for (const std::string& id : r.run.data.radar_ids) want += (want.empty() ? "" : ", ") + id;
    throw UsageError("rectified(plots): the plots are of radars " + have + ", the calibration of " + want);
  }
  return RectifiedColumns(r, log, data);
}

// Simulates run `run` of a problem (path, or JSON text) into the run folder
// `out_dir`, as `radreg simulate` does.
void SimulateInto(const std::string& problem, bool is_json, int run, bool measurement_noise, bool process_noise,
                  const std::string& out_dir) {
  py::gil_scoped_release release;
  Problem p;
  if (is_json) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(problem);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(InputErrorMessage("problem", 0, "", std::string("not JSON: ") + e.what()));
    }
    p = ProblemFromJson(j, "problem");
  } else {
    p = ReadProblem(problem);
  }
  if (run < 0) throw UsageError("--run must be >= 0");
  SimulationOptions o;
  o.measurement_noise = measurement_noise;
  o.process_noise = process_noise;
  WriteRunFolder(out_dir, Simulate(p, run, o));
}

// The filter (cli/filter.h FilterPlots) on plots (path or columns): the
// history as the CSV text of SPEC §5.6 that `radreg filter --history` writes.
std::string Filter(const py::object& plots, const std::string& sensors, bool sensors_is_json,
                   const std::string& plots_source, const std::string& sensors_source, const std::string& method,
                   const std::string& geometry) {
  const FilterOptions options = FilterOptionsFrom(method, geometry);
  const PlotLog log = PlotsFrom(plots, plots_source);
  py::gil_scoped_release release;
  const Sensors s = SensorsFrom(sensors, sensors_is_json, sensors_source);
  const FilterResult result = FilterPlots(log, s, options);
  std::ostringstream out;
  WriteHistory(out, result.history);
  return out.str();
}

// For tools/bench/python_overhead.py: the library call alone,
// RunCalibration on plots and sensors already in C++ memory, timed here
// (wall and process CPU seconds per repetition), with nothing of Python in
// the timed region.
std::vector<std::pair<double, double>> TimeLibraryCall(const py::object& plots, const std::string& sensors,
                                                       bool sensors_is_json, const py::dict& settings, int repeats) {
  const CalibrateSettings s = SettingsFrom(settings);
  const CalibrateOptions options = CalibrateOptionsFrom(s, false);
  const PlotLog log = PlotsFrom(plots, s.plots);
  const Sensors sensors_in = SensorsFrom(sensors, sensors_is_json, s.sensors);
  std::vector<std::pair<double, double>> times;
  py::gil_scoped_release release;
  for (int k = 0; k < repeats; ++k) {
    const auto cpu = [] {
      timespec t{};
      clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
      return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
    };
    const double c0 = cpu();
    const auto w0 = std::chrono::steady_clock::now();
    const CalibrationRun run = RunCalibration(options, log, sensors_in);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    times.emplace_back(wall, cpu() - c0);
  }
  return times;
}

}  // namespace
}  // namespace radreg

PYBIND11_MODULE(_core, m) {
  using namespace radreg;
  m.doc() = "radreg's C++ library (use the radreg package, not this module)";
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<UsageError> usage_error(m, "UsageError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const UsageError& e) {
      PyErr_SetString(usage_error.ptr(), e.what());
    }
  });

  py::class_<PyRun, std::shared_ptr<PyRun>>(m, "Run")
      .def("report_json", [](const PyRun& r) { return r.run.report.dump(2) + "\n"; },
           "The SPEC §5.4 report, the text `radreg calibrate --report` writes")
      .def("table", [](const PyRun& r) { return FormatReportTable(r.run.result, r.run.context); })
      .def("observability_summary", [](const PyRun& r) { return FormatObservabilitySummary(r.run.result); })
      .def("write_report", [](const PyRun& r, const std::string& path) { WriteReport(path, r.run.report); })
      .def("write_rectified",
           [](const PyRun& r, const std::string& path) { WriteRectifiedPlots(path, r.log, r.run.data, r.run.result); })
      .def("rectified", &Rectified, py::arg("plots"), py::arg("source"))
      .def_property_readonly("converged", [](const PyRun& r) { return r.run.result.converged; })
      .def_property_readonly("plots_source", [](const PyRun& r) { return r.log.source; });

  m.def("calibrate", &Calibrate, py::arg("plots"), py::arg("sensors"), py::arg("sensors_is_json"),
        py::arg("settings"), py::arg("observe"));
  m.def("plot_table", [](const py::object& plots, const std::string& source) {
    // The plots as the calibration sees them: for tests and for rectified().
    const PlotLog log = PlotsFrom(plots, source);
    return log.plots.size();
  });
  m.def("simulate_into", &SimulateInto);
  m.def("filter", &Filter);
  m.def("time_library_call", &TimeLibraryCall);
}
