// Scoring of one trajectory against truth: association, alignment and every
// metric of metrics.h in one call, and their report (table, JSON, CSV).
//
// Units: the Scores struct is SI (m, rad, fractions); the report prints
// the paper's units: drift rates and final error in % of distance, errors in
// m, heading errors in deg, KITTI translation in % and rotation in deg/100 m.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "wheelins/core/run_events.h"
#include "wheelins/evaluation/alignment.h"
#include "wheelins/evaluation/association.h"
#include "wheelins/evaluation/metrics.h"
#include "wheelins/evaluation/outages.h"

namespace wheelins {
struct TruthDescription;  // wheelins/core/io.h
namespace evaluation {

struct ScoreOptions {
  AssociationOptions association;
  AlignmentMode alignment = AlignmentMode::kStart;  // the paper's protocol
  double drift_increment = 100.0;                   // l [m]
  KittiOptions kitti;
  // false when the truth has no measured heading (TruthDescription,
  // wheelins/core/io.h; e.g. a GNSS antenna track): the vehicle heading
  // errors and the KITTI rotation are not computed (NaN, "n/a", JSON null)
  // and the table says so instead of printing them.
  bool score_heading = true;
  // GNSS outages (wheelins/core/outage_schedule.h, e.g. ReadOutageFile of a
  // run's gnss_outages.txt): with score_outages, Scores::outages holds their
  // statistics (outages.h), computed on the association BEFORE the alignment
  // above (the outage errors of an estimate in the truth's absolute frame;
  // the alignment still applies to every other figure). An empty list with
  // score_outages scores zero outages (every epoch is outside).
  bool score_outages = false;
  std::vector<TimeInterval> outages;
};

// Default decimation of the scored estimate epochs [s]
// (AssociationOptions::min_interval): at most 10 scored epochs per second,
// whatever the output rate, so that scoring a long run holds about 9 MB per
// hour (88 B per scored epoch) instead of the estimate and truth series.
// The figures are the paper's (drift at 100 m increments, RMS over time,
// KITTI segments every 10 m) and change only in noise (docs/ekf.md, "Running").
constexpr double kDefaultScoreInterval = 0.1;

// The options both wheelins_score and wheelins_run use by default for a
// truth file (TruthDescription, wheelins/core/io.h): with a heading, the
// paper's protocol (alignment start, heading scored); without one, alignment
// none and heading not scored; epochs decimated by kDefaultScoreInterval.
// One place, so that the two programs agree.
ScoreOptions DefaultScoreOptions(const std::string& truth_path);
// The same for a description already read (ReadTruthDescription(truth_path)).
ScoreOptions DefaultScoreOptions(const std::string& truth_path, const TruthDescription& description);

// The truth file `path` as a TruthSource (association.h), by ReadTruthFile's
// rule (wheelins/core/io.h): the project's truth file streamed
// (TruthStream, wheelins/core/truth_stream.h), a ".nav" reference read
// whole. InputError when it cannot be opened.
TruthSource OpenTruthSource(const std::string& path);

struct Scores {
  std::size_t epochs = 0;        // associated (scored) estimate epochs
  std::size_t outside_span = 0;  // estimate epochs outside the truth span
  std::size_t in_truth_gap = 0;  // estimate epochs inside a truth gap
  double duration = 0.0;         // [s] first to last associated epoch
  Alignment alignment;
  DriftRate drift;
  HorizontalErrors horizontal;
  HeadingErrors heading;
  KittiDrift kitti;
  bool heading_scored = true;    // ScoreOptions::score_heading
  bool outages_scored = false;   // ScoreOptions::score_outages
  OutageStats outages;           // unaligned (ScoreOptions::outages)
};

// Associates, aligns (options.alignment) and scores.
Scores Score(const Trajectory& estimate, const TruthSeries& truth, const ScoreOptions& options);
// The same on an existing association (aligned here, in the given copy:
// pass an rvalue to avoid copying a long association).
Scores Score(Association association, const ScoreOptions& options);

// Human-readable table of the figures (the paper's units); `label` names the
// estimate in the header line.
std::string FormatTable(const Scores& scores, const std::string& label);
// One JSON object with the figures in the paper's units, keys with unit
// suffixes (drift_mean_pct, heading_rms_deg, ...), the K drift rates
// (drift_rates_pct) and the KITTI figures per length (kitti_per_length);
// invalid figures are null. With outages scored, an "outages" object holds
// their summary (OutageFigures' keys), the scored outages ("list": start_s,
// end_s, epochs, largest_horizontal_m, largest_t_s, end_horizontal_m,
// end_t_s, distance_m) and the skipped ones ("skipped_list": start_s, end_s),
// docs/formats.md "Outage scores". With `events` (the run's, wheelins/core/
// run_events.h) an "events" key holds their counts by kind and their list
// with times (RunEventsJson).
std::string ToJson(const Scores& scores, const std::string& label,
                   const RunEvents* events = nullptr);
// The summary figures of the outage statistics in the report's units, keys
// with unit suffixes (count, skipped, largest_horizontal_rms_m, ...;
// docs/formats.md "Outage scores"); NaN = not available.
std::vector<std::pair<std::string, double>> OutageFigures(const OutageStats& outages);

// CSV: a header line and one row per call with the same keys as ToJson
// (invalid figures empty), for batch tables; with `outages` (rows of scores
// with outages scored) the OutageFigures columns follow, prefixed "outage_".
std::string CsvHeader(bool outages = false);
std::string CsvRow(const Scores& scores, const std::string& label);

}  // namespace evaluation
}  // namespace wheelins
