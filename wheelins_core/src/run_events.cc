// Run events: names, counts, summary lines, JSON and events.csv
// (run_events.h).
#include "wheelins/core/run_events.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "wheelins/core/error.h"
#include "wheelins/core/output_file.h"

namespace wheelins {
namespace {

constexpr const char* kHeader = "t_s,kind,detail";
constexpr RunEventKind kAllKinds[kRunEventKinds] = {
    RunEventKind::kGap, RunEventKind::kDivergence, RunEventKind::kReacquisition,
    RunEventKind::kRestart, RunEventKind::kSplit};

std::size_t Index(RunEventKind kind) { return static_cast<std::size_t>(kind); }

// The time as written (events.csv, the summary): 9 decimals, the data's
// resolution.
std::string TimeText(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9f", t);
  return buf;
}

// One line: newlines and carriage returns become spaces.
std::string OneLine(const std::string& s) {
  std::string out = s;
  for (char& c : out)
    if (c == '\n' || c == '\r') c = ' ';
  return out;
}

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

const char* RunEventKindName(RunEventKind kind) {
  switch (kind) {
    case RunEventKind::kGap: return "gap";
    case RunEventKind::kDivergence: return "divergence";
    case RunEventKind::kReacquisition: return "reacquisition";
    case RunEventKind::kRestart: return "restart";
    case RunEventKind::kSplit: return "split";
  }
  return "unknown";
}

std::array<std::size_t, kRunEventKinds> CountRunEvents(const RunEvents& events) {
  std::array<std::size_t, kRunEventKinds> n{};
  for (const RunEvent& e : events) ++n[Index(e.kind)];
  return n;
}

std::string RunEventCountsText(const RunEvents& events) {
  if (events.empty()) return "none";
  const auto n = CountRunEvents(events);
  std::string out;
  for (RunEventKind k : kAllKinds) {
    if (n[Index(k)] == 0) continue;
    out += (out.empty() ? "" : ", ") + std::to_string(n[Index(k)]) + " " + RunEventKindName(k);
  }
  return out;
}

RunEvents MergeRunEvents(const RunEvents& a, const RunEvents& b) {
  RunEvents out = a;
  out.insert(out.end(), b.begin(), b.end());
  std::stable_sort(out.begin(), out.end(),
                   [](const RunEvent& x, const RunEvent& y) { return x.t < y.t; });
  return out;
}

std::string FormatRunEvents(const RunEvents& events) {
  std::ostringstream os;
  os << "  events: " << events.size();
  if (!events.empty()) os << " (" << RunEventCountsText(events) << ")";
  os << "; " << kRunEventsFile << "\n";
  const std::size_t listed = std::min(events.size(), kMaxListedRunEvents);
  for (std::size_t i = 0; i < listed; ++i) {
    const RunEvent& e = events[i];
    os << "  event: t = " << TimeText(e.t) << " s, " << RunEventKindName(e.kind) << ": "
       << OneLine(e.detail) << "\n";
  }
  if (listed < events.size()) {
    os << "  event: ... " << events.size() - listed << " more in " << kRunEventsFile << "\n";
  }
  return os.str();
}

std::string RunEventsJson(const RunEvents& events) {
  std::ostringstream os;
  const auto n = CountRunEvents(events);
  os << "{\"total\": " << events.size() << ", \"counts\": {";
  for (std::size_t k = 0; k < kRunEventKinds; ++k) {
    os << (k ? ", " : "") << JsonString(RunEventKindName(kAllKinds[k])) << ": " << n[k];
  }
  const std::size_t listed = std::min(events.size(), kMaxListedRunEvents);
  os << "}, \"listed\": " << listed << ", \"list\": [";
  for (std::size_t i = 0; i < listed; ++i) {
    const RunEvent& e = events[i];
    os << (i ? ", " : "") << "{\"t_s\": " << TimeText(e.t)
       << ", \"kind\": " << JsonString(RunEventKindName(e.kind))
       << ", \"detail\": " << JsonString(OneLine(e.detail)) << "}";
  }
  os << "]}";
  return os.str();
}

void WriteRunEvents(const std::string& path, const RunEvents& events) {
  std::string text = std::string(kHeader) + "\n";
  for (const RunEvent& e : events) {
    text += TimeText(e.t) + "," + RunEventKindName(e.kind) + "," + OneLine(e.detail) + "\n";
  }
  WriteTextFile(path, text);
}

RunEvents ReadRunEvents(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the events file");
  std::string line;
  std::size_t number = 0;
  if (!std::getline(in, line) || line != kHeader) {
    throw InputError(path, "line 1",
                     "not an events file: the first line must be '" + std::string(kHeader) + "'");
  }
  ++number;
  RunEvents events;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    const std::string where = "line " + std::to_string(number);
    const std::size_t c1 = line.find(',');
    const std::size_t c2 = c1 == std::string::npos ? c1 : line.find(',', c1 + 1);
    if (c2 == std::string::npos) {
      throw InputError(path, where, "expected t_s,kind,detail, got '" + line + "'");
    }
    RunEvent e;
    const std::string t_text = line.substr(0, c1);
    char* end = nullptr;
    e.t = std::strtod(t_text.c_str(), &end);
    if (t_text.empty() || end != t_text.c_str() + t_text.size() || !std::isfinite(e.t)) {
      throw InputError(path, where + ", key t_s", "'" + t_text + "' is not a finite time [s]");
    }
    const std::string kind = line.substr(c1 + 1, c2 - c1 - 1);
    bool known = false;
    for (RunEventKind k : kAllKinds) {
      if (kind == RunEventKindName(k)) {
        e.kind = k;
        known = true;
      }
    }
    if (!known) {
      throw InputError(path, where + ", key kind",
                       "unknown event kind '" + kind +
                           "' (gap, divergence, reacquisition, restart, split)");
    }
    e.detail = line.substr(c2 + 1);
    events.push_back(std::move(e));
  }
  return events;
}

}  // namespace wheelins
