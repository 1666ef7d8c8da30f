// GNSS outage schedules and the outage file (outage_schedule.h).
#include "wheelins/core/outage_schedule.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <stdexcept>

#include "wheelins/core/error.h"
#include "io_util.h"

namespace wheelins {

std::vector<TimeInterval> SortedMerged(std::vector<TimeInterval> in) {
  std::sort(in.begin(), in.end(),
            [](const TimeInterval& a, const TimeInterval& b) { return a.start < b.start; });
  std::vector<TimeInterval> out;
  for (const TimeInterval& i : in) {
    if (!out.empty() && i.start <= out.back().end) {
      out.back().end = std::max(out.back().end, i.end);
    } else {
      out.push_back(i);
    }
  }
  return out;
}

std::vector<TimeInterval> OutageSchedule::Resolve(double t_begin, double t_end) const {
  std::vector<TimeInterval> raw;
  if (periodic && !std::isfinite(t_end)) {
    throw std::invalid_argument("OutageSchedule::Resolve: a schedule needs a finite end time");
  }
  if (periodic) {
    for (int k = 0; count < 0 || k < count; ++k) {
      const double start = t_begin + first + k * period;
      if (start >= t_end) break;
      raw.push_back({start, start + length});
    }
  } else {
    raw = list;
  }
  std::vector<TimeInterval> out;
  for (const TimeInterval& i : SortedMerged(raw)) {
    const TimeInterval c{std::max(i.start, t_begin), std::min(i.end, t_end)};
    if (c.end > c.start) out.push_back(c);
  }
  return out;
}

OutageSchedule ReadOutageSchedule(const ConfigReader& parent, const std::string& key) {
  OutageSchedule s;
  if (!parent.Has(key)) return s;
  if (parent.IsMapping(key)) {
    const ConfigReader m = parent.Child(key);
    s.periodic = true;
    s.length = m.Number("length", 1e-3, 1e7);
    s.period = m.Number("period", 1e-3, 1e7);
    s.first = m.Number("first", 0.0, 0.0, 1e9);
    s.count = m.Integer("count", -1, -1, 1000000);
    if (!(s.period > s.length)) {
      throw m.Error("period", "must be longer than length (" + std::to_string(s.length) + " s)");
    }
    m.CheckNoUnknownKeys();
    return s;
  }
  const std::vector<std::vector<double>> rows = parent.NumberRows(key, 2);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (!(rows[r][1] > rows[r][0])) {
      throw parent.Error(key, "row " + std::to_string(r) + ": end must be after start");
    }
    s.list.push_back({rows[r][0], rows[r][1]});
  }
  s.list = SortedMerged(s.list);
  return s;
}

bool InOutage(const std::vector<TimeInterval>& outages, double t) {
  auto it = std::upper_bound(outages.begin(), outages.end(), t,
                             [](double v, const TimeInterval& i) { return v < i.start; });
  if (it == outages.begin()) return false;
  --it;
  return t >= it->start && t < it->end;
}

void WriteOutageFile(const std::string& path, const std::vector<TimeInterval>& outages) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "", "cannot write the outage file");
  out << "# GNSS outages: start end [s] on the IMU's clock (epochs in [start, end) not used)\n";
  out << std::setprecision(15);
  for (const TimeInterval& i : outages) out << i.start << ' ' << i.end << '\n';
  if (!out) throw InputError(path, "", "write failed");
}

std::vector<TimeInterval> ReadOutageFile(const std::string& path) {
  static const char* const kNames[] = {"start", "end"};
  std::vector<TimeInterval> outages;
  // The text-table rules of every reader (io_util.h): '#' comments, blank
  // lines, the line and column of a field that is not a number.
  io_internal::ReadTextTable(path, {2}, /*allow_header=*/false,
                [&](std::size_t line, const double* v, std::size_t /*count*/) {
                  const std::string where = "line " + std::to_string(line);
                  io_internal::RequireFinite(path, where, v, 2, kNames);
                  const TimeInterval i{v[0], v[1]};
                  if (!(i.end > i.start)) throw InputError(path, where, "end must be after start");
                  if (!outages.empty() && i.start < outages.back().end) {
                    throw InputError(path, where, "outages must be in time order and not overlap");
                  }
                  outages.push_back(i);
                },
                {{"start", "end"}});
  return outages;
}

}  // namespace wheelins
