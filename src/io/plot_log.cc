// Plot log CSV (SPEC §5.1).
//
// The file is read in blocks by io/csv_util's CsvReader (the header, BOM,
// CRLF, the 16 MiB line bound); each block is split at line ends into one
// part per thread, the parts are parsed in parallel with CsvLines/CsvRow
// (the one strict number parser, std::from_chars: correctly rounded) and
// merged in file order, so that the plots, their ids, their line numbers
// and the error reported are those of a sequential reading.
#include "io/plot_log.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <thread>
#include <unordered_map>
#include <vector>

#include <glog/logging.h>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/huge_pages.h"
#include "util/input_error.h"
#include "io/plot_row.h"
#include "model/angles.h"

namespace radreg {
namespace {

constexpr const auto& kRequiredColumns = kPlotRequiredColumns;
constexpr const auto& kAttitudeColumns = kPlotAttitudeColumns;

// Index of `id` in `ids`, appending it on first appearance.
int IndexOf(const std::string& id, std::vector<std::string>* ids,
            std::unordered_map<std::string, int>* index) {
  const auto it = index->find(id);
  if (it != index->end()) return it->second;
  const int i = static_cast<int>(ids->size());
  ids->push_back(id);
  (*index)[id] = i;
  return i;
}

// The azimuth to write, in degrees within [0, 360).
double AzimuthDegreesForFile(double azimuth_rad) {
  double deg = DegreesForFile(WrapTwoPi(azimuth_rad));
  if (deg >= 360.0) deg = std::nextafter(360.0, 0.0);  // the largest double < 2 pi
  if (deg < 0.0) deg = 0.0;                             // cannot happen; be safe
  return deg;
}

}  // namespace

namespace {

// A part's ids: those known when its block began (the file's tables,
// read-only while the parts run) keep their index; an id new to the file
// gets index known + j, j its order of first appearance in the part, until
// the parts are merged. Looked up by text (views into the block).
class IdTable {
 public:
  explicit IdTable(const std::unordered_map<std::string, int>* known)
      : known_(known), next_(static_cast<int>(known->size())) {}

  int IndexOf(std::string_view id) {
    if (last_index_ >= 0 && id == last_) return last_index_;  // runs of the same id are common
    const auto it = local_.find(id);
    int i;
    if (it != local_.end()) {
      i = it->second;
    } else {
      const auto k = known_->find(std::string(id));
      if (k != known_->end()) {
        i = k->second;
      } else {
        i = next_++;
        new_ids_.emplace_back(id);
      }
      local_.emplace(id, i);
    }
    last_ = id;
    last_index_ = i;
    return i;
  }
  std::vector<std::string>& new_ids() { return new_ids_; }

 private:
  const std::unordered_map<std::string, int>* known_;
  int next_;
  std::unordered_map<std::string_view, int> local_;
  std::vector<std::string> new_ids_;
  std::string_view last_;
  int last_index_ = -1;
};

// One plot from a row, every check in the order of the columns' use
// (io/plot_row.h): when a row has several errors, the first of this order
// is reported. Radar and target are indices into the tables.
void ParsePlot(const CsvRow& row, const PlotColumns& c, IdTable* radars, IdTable* targets, Plot* plot) {
  Plot& p = *plot;
  p.line = row.line();
  p.time_s = row.Number(c.time);
  p.radar = radars->IndexOf(row.Identifier(c.radar));
  p.target = targets->IndexOf(row.TargetId(c.target));
  ParsePlotMeasurement(row, c, &p);
}

// One thread's share of a block of the file.
struct Part {
  std::string_view text;
  long line_before = 0;  // lines of the file before the part
  long lines = 0;        // lines of the part (its line ends, and a last line without one)
  size_t slots = 0;      // the most plots it can hold (CountLines)
  Plot* out = nullptr;   // room for `slots` plots
  size_t plots = 0;      // plots written there
  std::vector<std::string> new_radars, new_targets;  // ids new to the file, by first appearance in the part
  std::vector<int> radar_map, target_map;            // their index in the file's tables, once merged
  std::optional<CsvLineError> error;                 // the part's first bad line
  std::exception_ptr failure;                        // anything else (std::bad_alloc)
};

// Runs f(k) for k in [0, n): f(0) on this thread, the others on their own.
template <typename F>
void ForEachPart(size_t n, const F& f) {
  std::vector<std::thread> workers;
  for (size_t k = 1; k < n; ++k) workers.emplace_back(f, k);
  f(0);
  for (std::thread& w : workers) w.join();
}

// Counts the lines of a part (part->lines) and how many plots it can hold
// at most (part->slots): lines that are not blank, not a comment and at
// least `min_row_bytes` long. An upper bound of what CsvLines gives, so
// that no amount of blank or junk lines makes room for plots.
void CountLines(size_t min_row_bytes, Part* part) {
  long lines = 0;
  size_t slots = 0;
  const char* p = part->text.data();
  const char* const end = part->text.data() + part->text.size();
  while (p != end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    const char* const line_end = nl == nullptr ? end : nl;
    ++lines;
    const char* q = p;
    while (q != line_end && (*q == ' ' || *q == '\t')) ++q;
    const bool skipped = q == line_end || *q == '#' || *q == '\0' || (*q == '\r' && q + 1 == line_end);
    if (!skipped && static_cast<size_t>(line_end - p) >= min_row_bytes) ++slots;
    if (nl == nullptr) break;  // a last line without a line end
    p = nl + 1;
  }
  part->lines = lines;
  part->slots = slots;
}

void ParsePart(const std::vector<std::string>& columns, const PlotColumns& c,
               const std::unordered_map<std::string, int>& known_radars,
               const std::unordered_map<std::string, int>& known_targets, Part* part) {
  try {
    CsvLines lines(part->text, part->line_before);
    CsvRow row(&columns);
    IdTable radars(&known_radars), targets(&known_targets);
    try {
      std::string_view text;
      while (lines.NextRecord(&text)) {
        row.Split(text, lines.line());
        Plot p;
        ParsePlot(row, c, &radars, &targets, &p);
        CHECK_LT(part->plots, part->slots) << "CountLines counted too few plots";
        part->out[part->plots++] = p;
      }
    } catch (const CsvLineError& e) {
      part->error = e;
    }
    part->new_radars = std::move(radars.new_ids());
    part->new_targets = std::move(targets.new_ids());
  } catch (...) {
    part->failure = std::current_exception();
  }
}

// The text split into `n` parts at line ends near equal sizes.
std::vector<Part> SplitText(std::string_view text, size_t n) {
  std::vector<Part> parts(n);
  size_t from = 0;
  for (size_t k = 0; k < n; ++k) {
    size_t to = text.size();
    if (k + 1 < n) {
      const size_t goal = std::max(from, text.size() / n * (k + 1));
      const size_t nl = text.find('\n', goal);
      to = nl == std::string_view::npos ? text.size() : nl + 1;
    }
    parts[k].text = text.substr(from, to - from);
    from = to;
  }
  return parts;
}

// Makes room for `needed` plots; `estimate`: how many the whole file
// probably holds (0 if unknown).
void Reserve(std::vector<Plot>* plots, size_t needed, size_t estimate) {
  if (needed <= plots->capacity()) return;
  plots->reserve(std::max({needed, estimate, 2 * plots->capacity()}));
  AdviseHugePages(plots->data(), plots->capacity() * sizeof(Plot));
}

// A block is split into parts of at least this many bytes.
constexpr size_t kMinPartBytes = size_t{1} << 20;

}  // namespace

PlotLog ReadPlotLog(const std::string& path, const PlotLogReading& how) {
  const size_t threads = how.threads > 0 ? static_cast<size_t>(how.threads)
                                         : std::clamp<size_t>(std::thread::hardware_concurrency(), 1, 8);
  const size_t min_part_bytes = how.min_part_bytes > 0 ? how.min_part_bytes : kMinPartBytes;
  CsvReader csv(path, how.block_bytes);
  PlotColumns c;
  c.time = csv.RequireColumn("time_s");
  c.radar = csv.RequireColumn("radar");
  c.target = csv.RequireColumn("target");
  c.range = csv.RequireColumn("range_m");
  c.azimuth = csv.RequireColumn("azimuth_deg");
  c.elevation = csv.RequireColumn("elevation_deg");
  c.lat = csv.RequireColumn("lat_deg");
  c.lon = csv.RequireColumn("lon_deg");
  c.height = csv.RequireColumn("height_m");
  for (size_t k = 0; k < kAttitudeColumns.size(); ++k) c.attitude[k] = csv.Column(kAttitudeColumns[k]);

  PlotLog log;
  log.source = path;
  std::unordered_map<std::string, int> radar_index, target_index;
  std::error_code ec;
  const uintmax_t file_bytes = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
  size_t bytes_seen = 0;
  // A row that makes a plot has a comma between each two of the header's
  // columns and something in each of the nine required ones.
  const size_t min_row_bytes = csv.columns().size() - 1 + std::size(kRequiredColumns);
  // Each block of the file is split into parts parsed in parallel straight
  // into log.plots, then merged in file order: the parts' lines are counted
  // first (so every line number is the file's), the first part's error is
  // the one reported (the one a sequential reading meets first), and ids
  // new to the file are numbered in order of first appearance in the file.
  csv.ParseRest([&](std::string_view text, long line_before) -> long {
    const size_t n = std::clamp<size_t>(text.size() / min_part_bytes, 1, threads);
    std::vector<Part> parts = SplitText(text, n);
    ForEachPart(n, [&](size_t k) { CountLines(min_row_bytes, &parts[k]); });
    long lines = 0;
    size_t slots = 0;
    const size_t base = log.plots.size();
    for (Part& part : parts) {
      part.line_before = line_before + lines;
      lines += part.lines;
      slots += part.slots;
    }
    bytes_seen += text.size();
    const size_t needed = base + slots;
    Reserve(&log.plots, needed,
            file_bytes > bytes_seen ? static_cast<size_t>(static_cast<double>(needed) * 1.02 *
                                                          static_cast<double>(file_bytes) / static_cast<double>(bytes_seen))
                                    : 0);
    // The kernel zeroes fresh pages on first touch: done by the parts in
    // parallel (not by resize below, on this thread).
    size_t offset = base;
    for (Part& part : parts) {
      part.out = log.plots.data() + offset;  // valid after the resize: capacity is reserved
      offset += part.slots;
    }
    ForEachPart(n, [&](size_t k) { PrefaultForWriting(parts[k].out, parts[k].slots * sizeof(Plot)); });
    log.plots.resize(needed);

    ForEachPart(n, [&](size_t k) { ParsePart(csv.columns(), c, radar_index, target_index, &parts[k]); });

    const int known_radars = static_cast<int>(log.radar_ids.size());
    const int known_targets = static_cast<int>(log.target_ids.size());
    bool renumber = false;
    for (Part& part : parts) {
      if (part.failure) std::rethrow_exception(part.failure);
      if (part.error) throw csv.Error(*part.error);
      const auto merge = [&renumber](const std::vector<std::string>& ids_new, int known, std::vector<std::string>* ids,
                                     std::unordered_map<std::string, int>* index, std::vector<int>* map) {
        for (size_t j = 0; j < ids_new.size(); ++j) {
          map->push_back(IndexOf(ids_new[j], ids, index));
          renumber = renumber || map->back() != known + static_cast<int>(j);
        }
      };
      merge(part.new_radars, known_radars, &log.radar_ids, &radar_index, &part.radar_map);
      merge(part.new_targets, known_targets, &log.target_ids, &target_index, &part.target_map);
    }
    if (renumber) {
      ForEachPart(n, [&](size_t k) {
        Part& part = parts[k];
        for (size_t i = 0; i < part.plots; ++i) {
          Plot& p = part.out[i];
          if (p.radar >= known_radars) p.radar = part.radar_map[static_cast<size_t>(p.radar - known_radars)];
          if (p.target >= known_targets) p.target = part.target_map[static_cast<size_t>(p.target - known_targets)];
        }
      });
    }
    // Close the gaps that comments and blank lines left.
    Plot* end = log.plots.data() + base;
    for (const Part& part : parts) {
      if (part.out != end) std::move(part.out, part.out + part.plots, end);
      end += part.plots;
    }
    log.plots.resize(static_cast<size_t>(end - log.plots.data()));
    return lines;
  });
  if (log.plots.empty()) {
    throw InputError(InputErrorMessage(path, csv.header_line(), "", "no plots (only a header line)"));
  }
  return log;
}

void WritePlotLog(const std::string& path, const PlotLog& log) {
  bool any_unstabilised = false;
  for (const Plot& p : log.plots) any_unstabilised = any_unstabilised || !p.attitude.stabilized;
  const auto fail = [&path](long index, const std::string& field, const std::string& what) {
    throw InputError(InputErrorMessage(path, 0, field, "cannot write plot " + std::to_string(index) + ": " + what));
  };
  for (const std::vector<std::string>* ids : {&log.radar_ids, &log.target_ids}) {
    for (const std::string& id : *ids) {
      const bool radar = ids == &log.radar_ids;
      if (radar ? !IsIdentifier(id) : !IsTargetId(id)) {
        throw InputError(InputErrorMessage(path, 0, radar ? "radar" : "target",
                                           radar ? "cannot write: not an identifier ([A-Za-z0-9_.-]+) " + Quoted(id)
                                                 : "cannot write: not an identifier ([A-Za-z0-9_.:-]+) " + Quoted(id)));
      }
    }
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    for (size_t i = 0; i < std::size(kRequiredColumns); ++i) out << (i ? "," : "") << kRequiredColumns[i];
    if (any_unstabilised) {
      for (const char* c : kAttitudeColumns) out << "," << c;
    }
    out << "\n";
    long index = 0;
    for (const Plot& p : log.plots) {
      if (p.radar < 0 || static_cast<size_t>(p.radar) >= log.radar_ids.size()) {
        fail(index, "radar", "index " + std::to_string(p.radar) + " outside radar_ids");
      }
      if (p.target < 0 || static_cast<size_t>(p.target) >= log.target_ids.size()) {
        fail(index, "target", "index " + std::to_string(p.target) + " outside target_ids");
      }
      // Never write what ReadPlotLog would reject.
      if (p.measured.range < 0.0) fail(index, "range_m", "negative range " + FormatDouble(p.measured.range));
      if (!(p.measured.range >= kMinPlotRangeM)) {
        fail(index, "range_m", RangeBelowMinimum("(" + FormatDouble(p.measured.range) + ")"));
      }
      if (std::abs(p.measured.elevation) > DegToRad(90.0)) {
        fail(index, "elevation_deg", "elevation outside [-90, 90] degrees (" +
                                         FormatDouble(RadToDeg(p.measured.elevation)) + ")");
      }
      if (std::abs(p.radar_position.lat_deg) > 90.0) {
        fail(index, "lat_deg", "latitude outside [-90, 90] degrees (" + FormatDouble(p.radar_position.lat_deg) + ")");
      }
      const auto number = [&](double x, const char* field) {
        if (!std::isfinite(x)) fail(index, field, "not finite (" + FormatDouble(x) + ")");
        return FormatDouble(x);
      };
      out << number(p.time_s, "time_s") << ',' << log.radar_ids[p.radar] << ',' << log.target_ids[p.target]
          << ',' << number(p.measured.range, "range_m") << ','
          << number(std::isfinite(p.measured.azimuth) ? AzimuthDegreesForFile(p.measured.azimuth)
                                                      : p.measured.azimuth,
                    "azimuth_deg")
          << ',' << number(DegreesForFile(p.measured.elevation), "elevation_deg") << ','
          << number(p.radar_position.lat_deg, "lat_deg") << ',' << number(p.radar_position.lon_deg, "lon_deg")
          << ',' << number(p.radar_position.height_m, "height_m");
      if (any_unstabilised) {
        if (p.attitude.stabilized) {
          out << ",,,";
        } else {
          out << ',' << number(DegreesForFile(p.attitude.heading), "heading_deg") << ','
              << number(DegreesForFile(p.attitude.pitch), "pitch_deg") << ','
              << number(DegreesForFile(p.attitude.roll), "roll_deg");
        }
      }
      out << '\n';
      ++index;
    }
  });
}

}  // namespace radreg
