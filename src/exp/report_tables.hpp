#pragma once
// The report's tables: final eval return, eval cost, train cost rate and wall time per group,
// mean +- std over seeds, as CSV (for scripts) and Markdown (for notes and issues).
#include <string>
#include <vector>

#include "exp/report_data.hpp"

namespace ss::exp {

std::string summary_csv(const std::vector<RunData>& runs, const std::vector<Group>& groups);
std::string summary_markdown(const std::vector<RunData>& runs, const std::vector<Group>& groups);

// "-1234.5 ± 12.3" ("n/a" without values); `decimals` per quantity.
std::string mean_pm_std(const Stat& s, int decimals);

// The budget a group's costs are held to ("" when its environment has no cost).
std::string budget_text(const Group& g);

}  // namespace ss::exp
