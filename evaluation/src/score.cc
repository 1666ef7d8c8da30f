// Scoring and report (see wheelins/evaluation/score.h).
#include "wheelins/evaluation/score.h"

#include "wheelins/core/io.h"
#include "wheelins/core/truth_stream.h"

#include <cmath>
#include <cstdio>
#include <memory>
#include <iomanip>
#include <limits>
#include <sstream>
#include <utility>
#include <vector>

namespace wheelins {
namespace evaluation {
namespace {

constexpr double kPercent = 100.0;
constexpr double kPer100m = 100.0;  // rad/m -> rad/100 m
constexpr int kNameWidth = 36;      // table column widths [characters]
constexpr int kValueWidth = 14;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// The report's figures, in the paper's units; NaN = not available.
std::vector<std::pair<std::string, double>> Figures(const Scores& s) {
  const bool drift = s.drift.valid();
  const bool kitti = s.kitti.valid();
  std::vector<std::pair<std::string, double>> f = {
      {"epochs", static_cast<double>(s.epochs)},
      {"duration_s", s.duration},
      {"distance_m", s.horizontal.distance},
      {"drift_increment_m", s.drift.increment},
      {"drift_K", static_cast<double>(s.drift.K())},
      {"drift_mean_pct", drift ? s.drift.mean * kPercent : kNaN},
      {"drift_std_pct", drift ? s.drift.std * kPercent : kNaN},
      {"horizontal_rms_m", s.horizontal.rms},
      {"horizontal_max_m", s.horizontal.max},
      {"horizontal_final_m", s.horizontal.final},
      {"horizontal_final_pct",
       s.horizontal.distance > 0.0 ? s.horizontal.final_fraction * kPercent : kNaN},
      {"vertical_rms_m", s.horizontal.vertical_rms},
      {"heading_rms_deg", s.heading.rms * kRadToDeg},
      {"heading_max_deg", s.heading.max * kRadToDeg},
      {"kitti_segments", static_cast<double>(s.kitti.segments)},
      {"kitti_translation_pct", kitti ? s.kitti.translation * kPercent : kNaN},
      {"kitti_rotation_deg_per_100m", kitti ? s.kitti.rotation * kRadToDeg * kPer100m : kNaN},
      {"align_yaw_deg", s.alignment.yaw * kRadToDeg},
      {"align_tx_m", s.alignment.t.x()},
      {"align_ty_m", s.alignment.t.y()},
      {"align_tz_m", s.alignment.t.z()},
  };
  return f;
}

std::string Number(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string JsonNumber(double v) {
  const std::string n = Number(v);
  return n.empty() ? "null" : n;
}

// The "outages" object of ToJson (score.h).
std::string OutagesJson(const OutageStats& g) {
  std::ostringstream o;
  o << "{";
  const auto figures = OutageFigures(g);
  for (std::size_t k = 0; k < figures.size(); ++k)
    o << (k ? ", " : "") << JsonString(figures[k].first) << ": " << JsonNumber(figures[k].second);
  o << ", \"list\": [";
  for (std::size_t k = 0; k < g.outages.size(); ++k) {
    const OutageError& e = g.outages[k];
    o << (k ? ", " : "") << "{\"start_s\": " << JsonNumber(e.interval.start)
      << ", \"end_s\": " << JsonNumber(e.interval.end) << ", \"epochs\": " << e.epochs
      << ", \"largest_horizontal_m\": " << JsonNumber(e.largest)
      << ", \"largest_t_s\": " << JsonNumber(e.largest_t)
      << ", \"end_horizontal_m\": " << JsonNumber(e.end) << ", \"end_t_s\": " << JsonNumber(e.end_t)
      << ", \"distance_m\": " << JsonNumber(e.distance) << "}";
  }
  o << "], \"skipped_list\": [";
  for (std::size_t k = 0; k < g.skipped.size(); ++k)
    o << (k ? ", " : "") << "{\"start_s\": " << JsonNumber(g.skipped[k].start)
      << ", \"end_s\": " << JsonNumber(g.skipped[k].end) << "}";
  o << "]}";
  return o.str();
}

}  // namespace

std::vector<std::pair<std::string, double>> OutageFigures(const OutageStats& o) {
  return {
      {"count", static_cast<double>(o.outages.size())},
      {"skipped", static_cast<double>(o.skipped.size())},
      {"distance_m", o.distance},
      {"largest_horizontal_rms_m", o.largest_rms},
      {"largest_horizontal_max_m", o.largest_max},
      {"end_horizontal_rms_m", o.end_rms},
      {"largest_over_distance_pct", o.largest_over_distance * kPercent},
      {"outside_epochs", static_cast<double>(o.outside_epochs)},
      {"outside_horizontal_rms_m", o.outside_horizontal_rms},
      {"outside_heading_rms_deg", o.outside_heading_rms * kRadToDeg},
  };
}

Scores Score(Association aligned, const ScoreOptions& options) {
  Scores s;
  // Before the alignment: the outage errors of the estimate as it is
  // (outages.h, score.h ScoreOptions::outages).
  if (options.score_outages) {
    s.outages_scored = true;
    s.outages = OutageStatistics(aligned, options.outages, options.score_heading);
  }
  s.alignment = ComputeAlignment(aligned, options.alignment);
  ApplyAlignment(s.alignment, &aligned);
  s.epochs = aligned.epochs.size();
  s.outside_span = aligned.outside_span;
  s.in_truth_gap = aligned.in_truth_gap;
  s.duration = aligned.epochs.back().t - aligned.epochs.front().t;
  s.drift = PaperDriftRate(aligned, options.drift_increment);
  s.horizontal = HorizontalPositionErrors(aligned);
  s.heading = VehicleHeadingErrors(aligned);
  s.kitti = KittiSegmentDrift(aligned, options.kitti);
  if (!options.score_heading) {
    s.heading_scored = false;
    s.heading.rms = kNaN;
    s.heading.max = kNaN;
    s.kitti.rotation = kNaN;
    for (KittiLengthError& le : s.kitti.per_length) le.rotation = kNaN;
  }
  return s;
}

ScoreOptions DefaultScoreOptions(const std::string& truth_path) {
  return DefaultScoreOptions(truth_path, ReadTruthDescription(truth_path));
}

ScoreOptions DefaultScoreOptions(const std::string& truth_path, const TruthDescription& description) {
  ScoreOptions o;
  o.association.truth_name = truth_path;
  o.score_heading = description.has_heading;
  // kStart takes the initial heading from the truth: without one, nothing
  // is fitted (the estimate must start in the truth's frame).
  o.alignment = o.score_heading ? AlignmentMode::kStart : AlignmentMode::kNone;
  o.association.min_interval = kDefaultScoreInterval;
  return o;
}

TruthSource OpenTruthSource(const std::string& path) {
  if (IsI2NavPath(path)) {
    auto series = std::make_shared<TruthSeries>(ReadTruthFile(path));
    auto next = std::make_shared<std::size_t>(0);
    return [series, next](TruthRecord* r) {
      if (*next >= series->size()) return false;
      *r = (*series)[(*next)++];
      return true;
    };
  }
  auto stream = std::make_shared<TruthStream>(path);
  return [stream](TruthRecord* r) { return stream->Next(r); };
}

Scores Score(const Trajectory& estimate, const TruthSeries& truth, const ScoreOptions& options) {
  return Score(Associate(estimate, truth, options.association), options);
}

std::string FormatTable(const Scores& s, const std::string& label) {
  std::ostringstream o;
  char line[128];
  const auto row = [&o](const std::string& name, const std::string& value, const char* unit) {
    o << "  " << std::left << std::setw(kNameWidth) << name << std::right
      << std::setw(kValueWidth) << (value.empty() ? "n/a" : value) << " " << unit << "\n";
  };
  const auto fixed = [](double v, int digits) {
    if (!std::isfinite(v)) return std::string();
    char buf[64];
    std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
    return std::string(buf);
  };
  const bool drift = s.drift.valid();
  o << "Score of " << label << " (alignment: " << AlignmentModeName(s.alignment.mode);
  if (s.alignment.mode != AlignmentMode::kNone)
    o << ", yaw " << fixed(s.alignment.yaw * kRadToDeg, 4) << " deg, t = ["
      << fixed(s.alignment.t.x(), 3) << ", " << fixed(s.alignment.t.y(), 3) << ", "
      << fixed(s.alignment.t.z(), 3) << "] m" << (s.alignment.degenerate ? ", DEGENERATE" : "");
  o << ")\n";
  row("scored epochs", std::to_string(s.epochs), "");
  if (s.outside_span + s.in_truth_gap > 0)
    row("dropped epochs (outside / in gap)",
        std::to_string(s.outside_span) + " / " + std::to_string(s.in_truth_gap), "");
  row("duration", fixed(s.duration, 2), "s");
  row("distance (reference)", fixed(s.horizontal.distance, 2), "m");
  std::snprintf(line, sizeof(line), "drift rate MEAN (l = %g m, K = %d)", s.drift.increment,
                s.drift.K());
  row(line, drift ? fixed(s.drift.mean * kPercent, 3) : "", "%");
  row("drift rate STD", drift ? fixed(s.drift.std * kPercent, 3) : "", "%");
  row("horizontal error RMS", fixed(s.horizontal.rms, 3), "m");
  row("horizontal error MAX", fixed(s.horizontal.max, 3), "m");
  row("horizontal error final", fixed(s.horizontal.final, 3), "m");
  row("horizontal error final / distance",
      s.horizontal.distance > 0.0 ? fixed(s.horizontal.final_fraction * kPercent, 3) : "", "%");
  row("vertical error RMS", fixed(s.horizontal.vertical_rms, 3), "m");
  if (s.heading_scored) {
    row("vehicle heading error RMS", fixed(s.heading.rms * kRadToDeg, 3), "deg");
    row("vehicle heading error MAX", fixed(s.heading.max * kRadToDeg, 3), "deg");
  } else {
    o << "  vehicle heading and KITTI rotation: not scored (the truth has no heading)\n";
  }
  std::snprintf(line, sizeof(line), "KITTI translation (%d segments)", s.kitti.segments);
  row(line, s.kitti.valid() ? fixed(s.kitti.translation * kPercent, 3) : "", "%");
  if (s.heading_scored)
    row("KITTI rotation", s.kitti.valid() ? fixed(s.kitti.rotation * kRadToDeg * kPer100m, 4) : "",
        "deg/100m");
  for (const KittiLengthError& le : s.kitti.per_length) {
    if (le.segments == 0) continue;
    std::snprintf(line, sizeof(line), "    KITTI %4.0f m (%d segments)", le.length, le.segments);
    o << line << ": " << fixed(le.translation * kPercent, 3) << " %";
    if (s.heading_scored) o << ", " << fixed(le.rotation * kRadToDeg * kPer100m, 4) << " deg/100m";
    o << "\n";
  }
  if (!s.outages_scored) return o.str();
  const OutageStats& g = s.outages;
  o << "  GNSS outages (not aligned: the estimate as written, in the truth's frame)\n";
  row("outages scored / skipped",
      std::to_string(g.outages.size()) + " / " + std::to_string(g.skipped.size()), "");
  row("largest horizontal error RMS", fixed(g.largest_rms, 3), "m");
  row("largest horizontal error MAX", fixed(g.largest_max, 3), "m");
  row("horizontal error at the end RMS", fixed(g.end_rms, 3), "m");
  row("sum largest / sum distance", fixed(g.largest_over_distance * kPercent, 3), "%");
  row("horizontal error RMS outside", fixed(g.outside_horizontal_rms, 3), "m");
  if (s.heading_scored)
    row("vehicle heading error RMS outside", fixed(g.outside_heading_rms * kRadToDeg, 3), "deg");
  for (const OutageError& k : g.outages) {
    std::snprintf(line, sizeof(line), "    outage [%.2f, %.2f) s, %.1f m", k.interval.start,
                  k.interval.end, k.distance);
    o << line << ": largest " << fixed(k.largest, 3) << " m, end " << fixed(k.end, 3) << " m\n";
  }
  for (const TimeInterval& k : g.skipped) {
    std::snprintf(line, sizeof(line), "    outage [%.2f, %.2f) s: SKIPPED (no estimate epoch inside)",
                  k.start, k.end);
    o << line << "\n";
  }
  return o.str();
}

std::string ToJson(const Scores& s, const std::string& label, const RunEvents* events) {
  std::ostringstream o;
  o << "{\"label\": " << JsonString(label) << ", \"alignment\": "
    << JsonString(AlignmentModeName(s.alignment.mode));
  for (const auto& kv : Figures(s)) o << ", " << JsonString(kv.first) << ": " << JsonNumber(kv.second);
  o << ", \"drift_rates_pct\": [";
  for (std::size_t k = 0; k < s.drift.rates.size(); ++k)
    o << (k ? ", " : "") << Number(s.drift.rates[k] * kPercent);
  o << "], \"kitti_per_length\": [";
  for (std::size_t k = 0; k < s.kitti.per_length.size(); ++k) {
    const KittiLengthError& le = s.kitti.per_length[k];
    const bool valid = le.segments > 0;
    const std::string t = valid ? Number(le.translation * kPercent) : "null";
    const std::string r = valid && std::isfinite(le.rotation)
                              ? Number(le.rotation * kRadToDeg * kPer100m)
                              : "null";
    o << (k ? ", " : "") << "{\"length_m\": " << Number(le.length)
      << ", \"segments\": " << le.segments << ", \"translation_pct\": " << t
      << ", \"rotation_deg_per_100m\": " << r << "}";
  }
  o << "]";
  if (s.outages_scored) o << ", \"outages\": " << OutagesJson(s.outages);
  if (events != nullptr) o << ", \"events\": " << RunEventsJson(*events);
  o << "}";
  return o.str();
}

std::string CsvHeader(bool outages) {
  std::string h = "label,alignment";
  for (const auto& kv : Figures(Scores{})) h += "," + kv.first;
  if (outages)
    for (const auto& kv : OutageFigures(OutageStats{})) h += ",outage_" + kv.first;
  return h;
}

std::string CsvRow(const Scores& s, const std::string& label) {
  std::string r = CsvField(label) + "," + AlignmentModeName(s.alignment.mode);
  for (const auto& kv : Figures(s)) r += "," + Number(kv.second);
  if (s.outages_scored)
    for (const auto& kv : OutageFigures(s.outages)) r += "," + Number(kv.second);
  return r;
}

}  // namespace evaluation
}  // namespace wheelins
