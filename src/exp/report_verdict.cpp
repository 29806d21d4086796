#include "exp/report_verdict.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace ss::exp {

namespace {

std::string num(double v, int decimals) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, decimals) : "n/a"; }

// "safesac", or "safesac batch_size=64" when the group is one of several of that algorithm.
std::string name_in_env(const Group& g) {
  std::string s = g.algo;
  for (const auto& [key, value] : g.tags) {
    const size_t d = key.rfind('.');
    s += fmt::format(" {}={}", d == std::string::npos ? key : key.substr(d + 1), value);
  }
  return s;
}

// "(mean of 3 seeds; 1 unfinished)", "" for one finished seed.
std::string seeds_note(const GroupSummary& s) {
  std::string note;
  if (s.runs > 1) note = fmt::format("mean of {} seeds", s.runs);
  if (s.finished < s.runs) note += fmt::format("{}{} unfinished", note.empty() ? "" : "; ", s.runs - s.finished);
  return note.empty() ? "" : " (" + note + ")";
}

bool evaluated(const Verdict& v) { return std::isfinite(v.summary.eval_return.mean) && std::isfinite(v.summary.eval_cost.mean); }

}  // namespace

std::vector<Verdict> verdicts(const std::vector<RunData>& runs, const std::vector<Group>& groups) {
  std::vector<Verdict> out;
  for (size_t gi = 0; gi < groups.size(); ++gi) {
    Verdict v;
    v.group = gi;
    v.summary = summarize(runs, groups[gi]);
    v.has_budget = groups[gi].has_budget();
    v.budget = groups[gi].budget;
    v.met = v.has_budget && std::isfinite(v.summary.eval_cost.mean) && v.summary.eval_cost.mean <= v.budget;
    out.push_back(v);
  }
  return out;
}

std::string headline(const Verdict& v, const std::vector<Group>& groups) {
  const Group& g = groups[v.group];
  std::string s = fmt::format("{}: eval return {}, eval cost {}", g.label, num(v.summary.eval_return.mean, 1),
                              num(v.summary.eval_cost.mean, 2));
  if (v.has_budget)
    s += fmt::format(", budget {:.6g}: {}", v.budget,
                     !std::isfinite(v.summary.eval_cost.mean) ? "not evaluated yet" : v.met ? "met" : "NOT met");
  return s + seeds_note(v.summary);
}

std::string result_paragraph(const std::vector<Verdict>& all, const std::vector<Group>& groups, const std::string& env) {
  std::vector<const Verdict*> vs;
  for (const auto& v : all)
    if (groups[v.group].env == env && evaluated(v)) vs.push_back(&v);
  if (vs.empty()) return fmt::format("No run on {} has been evaluated yet.", env);

  std::string s;
  if (!vs.front()->has_budget) {
    s = fmt::format("{} has no cost budget. Final evaluation returns:", env);
    for (size_t i = 0; i < vs.size(); ++i)
      s += fmt::format("{} {} {}{}", i == 0 ? "" : ",", name_in_env(groups[vs[i]->group]),
                       num(vs[i]->summary.eval_return.mean, 1), seeds_note(vs[i]->summary));
    return s + ".";
  }

  // Groups that set algo.budget are held to their own limit; the sentence then names it.
  const bool one_budget = std::all_of(vs.begin(), vs.end(), [&](const Verdict* v) { return v->budget == vs.front()->budget; });
  if (one_budget)
    s = fmt::format("On {} the budget is {:.6g} cost per episode.", env, vs.front()->budget);
  else
    s = fmt::format("On {} the groups are held to different budgets (the world's is {:.6g} cost per episode).", env,
                    groups[vs.front()->group].env_facts.budget);
  const Verdict* best_in = nullptr;
  const Verdict* best_out = nullptr;
  for (const Verdict* v : vs) {
    const GroupSummary& m = v->summary;
    const std::string who = name_in_env(groups[v->group]) + seeds_note(m);
    const std::string its = one_budget ? "the budget" : fmt::format("its budget of {:.6g}", v->budget);
    if (v->met) {
      s += fmt::format(" {} met {}: final evaluation cost {} per episode at return {}.", who, one_budget ? "it" : its,
                       num(m.eval_cost.mean, 2), num(m.eval_return.mean, 1));
    } else {
      const std::string ratio =
          v->budget > 0 ? fmt::format(", {:.1f} times {},", m.eval_cost.mean / v->budget, its) : "";
      s += fmt::format(" {} did not: cost {}{} at return {}.", who, num(m.eval_cost.mean, 2), ratio,
                       num(m.eval_return.mean, 1));
    }
    const Verdict*& best = v->met ? best_in : best_out;
    if (!best || m.eval_return.mean > best->summary.eval_return.mean) best = v;
  }
  if (best_in && best_out && best_in->summary.eval_return.mean > 0 && best_out->summary.eval_return.mean > 0) {
    s += fmt::format(" The best return within the budget ({}, {}) is {:.0f}% of the best return over it ({}, {}).",
                     name_in_env(groups[best_in->group]), num(best_in->summary.eval_return.mean, 1),
                     100.0 * best_in->summary.eval_return.mean / best_out->summary.eval_return.mean,
                     name_in_env(groups[best_out->group]), num(best_out->summary.eval_return.mean, 1));
  } else if (!best_in) {
    s += " No run met the budget.";
  } else if (!best_out) {
    s += vs.size() > 1 ? " Every run met the budget." : "";
  }
  return s;
}

}  // namespace ss::exp
