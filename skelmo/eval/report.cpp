#include "skelmo/eval/report.h"

#include <cstdio>
#include <set>
#include <sstream>
#include <vector>

namespace skelmo::eval {
namespace {

// MPJPE per family (columns) and method (rows), with the case count per family.
std::string family_table(const nlohmann::json& results) {
  std::set<std::string> families;
  for (const auto& [method, r] : results.at("methods").items())
    for (const auto& [family, m] : r.at("by_family").items()) families.insert(family);
  if (families.size() < 2) return "";
  std::ostringstream out;
  out << "\n### MPJPE per family\n\n| method |";
  for (const auto& f : families) out << " " << f << " |";
  out << "\n|---|";
  for (size_t i = 0; i < families.size(); ++i) out << "---|";
  out << "\n";
  for (const auto& [method, r] : results.at("methods").items()) {
    out << "| " << method << " |";
    for (const auto& f : families) {
      const auto& by_family = r.at("by_family");
      if (!by_family.contains(f) || !by_family.at(f).contains("mpjpe")) {
        out << " - |";
        continue;
      }
      const auto& mean = by_family.at(f).at("mpjpe").at("mean_of_k");
      char cell[64];
      std::snprintf(cell, sizeof cell, " %.4f (%d) |", mean.at("mean").get<double>(),
                    mean.at("count").get<int>());
      out << cell;
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace

std::string results_table(const nlohmann::json& results) {
  static const std::vector<std::pair<std::string, std::string>> columns = {
      {"mpjpe_before_ik", "MPJPE before IK"},
      {"mpjpe", "MPJPE"},
      {"mpjpe_root_aligned", "MPJPE, root-aligned"},
      {"heading_error_degrees", "heading error, deg"},
      {"mpjpe_first_window", "MPJPE, first window"},
      {"mpjpe_swapped", "MPJPE before IK, swapped video"},
      {"cd", "CD"},
      {"vertex_mse", "vertex MSE"},
      {"vertex_cd", "vertex CD"},
      {"bone_length_error", "bone error"},
      {"foot_sliding", "foot sliding /s"},
      {"jitter", "jitter /s^2"},
      {"reprojection_px", "reproj. px"}};
  const auto& protocol = results.at("protocol");
  std::ostringstream out;
  out << "Protocol: " << protocol.at("cases") << " " << protocol.at("split").get<std::string>()
      << " cases, " << protocol.at("frames") << " frames, "
      << protocol.at("camera").get<std::string>() << "; " << protocol.at("samples")
      << " sample(s) per case, mean over cases of the per-case mean (best of k in brackets when "
         "k > 1), +- the spread over cases. Lower is better.\n";
  const bool best = protocol.at("samples").get<int>() > 1;
  for (const std::string group :
       {"unseen_family", "unseen_motion", "unseen_species", "held_out_character", "overall"}) {
    std::ostringstream table;
    table << "\n### " << group << "\n\n| method |";
    for (const auto& [key, title] : columns) table << " " << title << " |";
    table << " s/case |\n|---|";
    for (size_t i = 0; i <= columns.size(); ++i) table << "---|";
    table << "\n";
    bool any = false;
    for (const auto& [method, r] : results.at("methods").items()) {
      const auto& by_split = r.at("by_split");
      const nlohmann::json* m = nullptr;
      if (group == "overall")
        m = &by_split.at("overall");
      else if (by_split.at("categories").contains(group))
        m = &by_split.at("categories").at(group);
      if (!m) continue;
      any = true;
      table << "| " << method << " |";
      for (const auto& [key, title] : columns) {
        if (!m->contains(key)) {
          table << " - |";
          continue;
        }
        const auto& mean = m->at(key).at("mean_of_k");
        char cell[96];
        std::snprintf(cell, sizeof cell, " %.4f +- %.4f", mean.at("mean").get<double>(),
                      mean.at("std").get<double>());
        table << cell;
        if (best) {
          std::snprintf(cell, sizeof cell, " (%.4f)",
                        m->at(key).at("best_of_k").at("mean").get<double>());
          table << cell;
        }
        table << " |";
      }
      char cell[32];
      if (r.contains("seconds_per_case"))
        std::snprintf(cell, sizeof cell, " %.2f |\n",
                      r.at("seconds_per_case").at("mean").get<double>());
      else
        std::snprintf(cell, sizeof cell, " - |\n");
      table << cell;
    }
    if (any) out << table.str();
  }
  out << family_table(results);
  return out.str();
}

}  // namespace skelmo::eval
