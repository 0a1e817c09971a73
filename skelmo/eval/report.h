#pragma once
// The Markdown report of an evaluation's results.json: one table per group (unseen families,
// unseen motions, unseen species, held-out characters, overall) with a row per method, then MPJPE
// per family. torch-free.
#include <nlohmann/json.hpp>
#include <string>

namespace skelmo::eval {

std::string results_table(const nlohmann::json& results);

}  // namespace skelmo::eval
