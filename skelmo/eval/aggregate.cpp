#include "skelmo/eval/aggregate.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "skelmo/core/error.h"

namespace skelmo::eval {
namespace {

nlohmann::json best_and_mean(const std::vector<double>& best, const std::vector<double>& mean) {
  return {{"best_of_k", to_json(summarize(best))}, {"mean_of_k", to_json(summarize(mean))}};
}

}  // namespace

Summary summarize(const std::vector<double>& values) {
  Summary s;
  s.count = int64_t(values.size());
  if (values.empty()) return s;
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / double(values.size());
  double squares = 0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(squares / double(values.size()));
  return s;
}

nlohmann::json to_json(const Summary& summary) {
  return {{"mean", summary.mean}, {"std", summary.std}, {"count", summary.count}};
}

void Aggregate::add(const std::string& category, const std::string& metric,
                    const std::vector<double>& samples) {
  if (samples.empty())
    throw InputError("aggregate: " + category + " " + metric +
                     ": a case needs at least one sample");
  for (double v : samples)
    if (!std::isfinite(v))
      throw InputError("aggregate: " + category + " " + metric + ": value " + std::to_string(v) +
                       " is not finite");
  Values& values = categories_[category][metric];
  values.best.push_back(*std::min_element(samples.begin(), samples.end()));
  values.mean.push_back(std::accumulate(samples.begin(), samples.end(), 0.0) /
                        double(samples.size()));
}

nlohmann::json Aggregate::to_json() const {
  nlohmann::json categories = nlohmann::json::object();
  std::map<std::string, Values> overall;
  for (const auto& [category, metrics] : categories_)
    for (const auto& [metric, values] : metrics) {
      categories[category][metric] = best_and_mean(values.best, values.mean);
      Values& all = overall[metric];
      all.best.insert(all.best.end(), values.best.begin(), values.best.end());
      all.mean.insert(all.mean.end(), values.mean.begin(), values.mean.end());
    }
  nlohmann::json pooled = nlohmann::json::object();
  for (const auto& [metric, values] : overall)
    pooled[metric] = best_and_mean(values.best, values.mean);
  return {{"overall", pooled}, {"categories", categories}};
}

}  // namespace skelmo::eval
