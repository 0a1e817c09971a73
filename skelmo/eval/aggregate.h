#pragma once
// Per-category and overall summaries of per-case metric values for the evaluator's report
// (paper Sec. 5: per category and overall). A case may have k samples (eval.samples); each metric
// then contributes its best (lowest: every metric here is lower-is-better) and its mean over the
// k samples, and those per-case values are summarized over cases. torch-free.
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace skelmo::eval {

// Mean and population standard deviation (divides by n, so one value has std 0) of `values`.
struct Summary {
  double mean = 0, std = 0;
  int64_t count = 0;
};
Summary summarize(const std::vector<double>& values);
nlohmann::json to_json(const Summary& summary);  // {"mean", "std", "count"}

class Aggregate {
 public:
  // One case's values of `metric` over its k >= 1 samples. Throws InputError for no samples or
  // a value that is not finite.
  void add(const std::string& category, const std::string& metric,
           const std::vector<double>& samples);
  // {"overall": {metric: {"best_of_k": Summary, "mean_of_k": Summary}},
  //  "categories": {category: {metric: {...}}}}; overall pools every category's cases.
  nlohmann::json to_json() const;

 private:
  struct Values {
    std::vector<double> best, mean;  // [cases]
  };
  std::map<std::string, std::map<std::string, Values>> categories_;  // category -> metric
};

}  // namespace skelmo::eval
