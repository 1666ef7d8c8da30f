// The measurement registry (registry.h).
#include "wheelins/frontend/registry.h"

#include <algorithm>
#include <stdexcept>

namespace wheelins {
namespace frontend {

MeasurementRegistry& MeasurementRegistry::Global() {
  static MeasurementRegistry registry;
  return registry;
}

const MeasurementKind& MeasurementRegistry::Register(MeasurementRegistration r) {
  if (r.kind.name.empty() || r.section.empty()) {
    throw std::invalid_argument("measurement registry: a registration needs a name and a section");
  }
  if (!r.open) {
    throw std::invalid_argument("measurement registry: '" + r.kind.name +
                                "' has no open function (the reader of its input)");
  }
  for (const auto& e : entries_) {
    if (e->kind.name == r.kind.name || e->section == r.section) {
      throw std::invalid_argument("measurement registry: '" + r.kind.name + "' (section '" +
                                  r.section + "') clashes with the registered '" + e->kind.name +
                                  "' (section '" + e->section + "')");
    }
  }
  if (r.kind.count_key.empty()) r.kind.count_key = r.section;
  entries_.push_back(std::make_unique<MeasurementRegistration>(std::move(r)));
  return entries_.back()->kind;
}

const MeasurementRegistration* MeasurementRegistry::FindSection(const std::string& section) const {
  for (const auto& e : entries_) {
    if (e->section == section) return e.get();
  }
  return nullptr;
}

std::vector<const MeasurementRegistration*> MeasurementRegistry::registrations() const {
  std::vector<const MeasurementRegistration*> out;
  for (const auto& e : entries_) out.push_back(e.get());
  return out;
}

std::vector<std::string> MeasurementRegistry::sections() const {
  std::vector<std::string> out;
  for (const auto& e : entries_) out.push_back(e->section);
  return out;
}

MeasurementSources OpenSources(const ConfigReader& root,
                                                           const RunConfig& run,
                                                           const MeasurementRegistry& registry) {
  MeasurementSources sources;
  for (const MeasurementRegistration* r : registry.registrations()) {
    if (!root.Has(r->section)) continue;
    const ConfigReader section = root.Child(r->section);
    for (const std::string& key : section.Keys()) {
      if (std::find(r->keys.begin(), r->keys.end(), key) == r->keys.end()) {
        std::string known;
        for (const std::string& k : r->keys) known += (known.empty() ? "" : ", ") + k;
        throw section.Error(key, "not a key of the '" + r->kind.name + "' measurement (its keys: " +
                                     known + ")");
      }
    }
    sources.push_back(r->open(section, run, r->kind));
  }
  return sources;
}

std::string SourceReports(const MeasurementSources& sources) {
  std::string text;
  for (const auto& s : sources) text += s->Report();
  return text;
}

void WriteSourceFiles(const MeasurementSources& sources, const std::string& out_dir) {
  for (const auto& s : sources) s->WriteFiles(out_dir);
}

std::vector<TimeInterval> SourceOutages(const MeasurementSources& sources) {
  std::vector<TimeInterval> all;
  for (const auto& s : sources) {
    const std::vector<TimeInterval> o = s->Outages();
    all.insert(all.end(), o.begin(), o.end());
  }
  return SortedMerged(std::move(all));
}

}  // namespace frontend
}  // namespace wheelins
