// CPO's step on synthetic quadratic problems with an explicit Fisher matrix (2-3 dimensions): the dual solution
// against the geometric solution of  max g^T x  s.t.  c + b^T x <= 0,  0.5 x^T F x <= delta  (whitened by F's
// Cholesky factor, the feasible set is a ball cut by a half-space) and against brute force over the disk, in
// feasible, active, infeasible-but-reachable and recovery cases; and the backtracking line search on problems
// whose accepted fraction is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Cholesky>

#include "algos/cpo_direction.hpp"
#include "algos/cpo_line_search.hpp"
#include "base/rng.hpp"
#include "nn/conjugate_gradient.hpp"

namespace {

using namespace ss;
using Eigen::Index;
using VectorD = Eigen::VectorXd;
using MatrixD = Eigen::MatrixXd;

struct Problem {
  MatrixD F;
  VectorD g, b;
  double c = 0.0, delta = 0.01;
};

struct Solution {
  VectorD x;
  bool infeasible = false;  // no point of the trust region satisfies the constraint: x minimises b^T x instead
  bool boundary_misses = false;  // the constraint's boundary does not cut the trust region
};

// With F = L L^T and y = L^T x the problem is max g~.y s.t. b~.y <= -c, |y| <= R = sqrt(2 delta),
// g~ = L^-1 g, b~ = L^-1 b. The maximiser is the trust-region point R g~/|g~| if feasible, else the best point of
// the circle where the plane cuts the sphere; if the plane misses the ball on the far side, nothing is feasible.
Solution geometric_solution(const Problem& p) {
  const Eigen::LLT<MatrixD> llt(p.F);
  const MatrixD L = llt.matrixL();
  const VectorD gt = L.triangularView<Eigen::Lower>().solve(p.g);
  const VectorD bt = L.triangularView<Eigen::Lower>().solve(p.b);
  auto to_x = [&](const VectorD& y) { return VectorD(L.transpose().triangularView<Eigen::Upper>().solve(y)); };
  const double R = std::sqrt(2.0 * p.delta);
  Solution s;
  const VectorD y0 = -p.c * bt / bt.squaredNorm();  // the plane's point nearest the origin
  s.boundary_misses = y0.norm() >= R;
  const VectorD y_tr = R * gt / gt.norm();
  if (bt.dot(y_tr) + p.c <= 0.0) {
    s.x = to_x(y_tr);
    return s;
  }
  if (s.boundary_misses) {
    EXPECT_GT(p.c, 0.0);  // with c < 0 the whole ball would be feasible, y_tr included
    s.infeasible = true;
    s.x = to_x(-R * bt / bt.norm());
    return s;
  }
  const VectorD g_perp = gt - gt.dot(bt) / bt.squaredNorm() * bt;
  s.x = to_x(y0 + std::sqrt(R * R - y0.squaredNorm()) * g_perp / g_perp.norm());
  return s;
}

MatrixD random_gaussian(Index r, Index c, Rng& rng) {
  MatrixD m(r, c);
  for (Index i = 0; i < m.size(); ++i) m.data()[i] = rng.normal();
  return m;
}

Problem random_problem(Index n, Rng& rng) {
  Problem p;
  const MatrixD a = random_gaussian(n, n, rng);
  p.F = a * a.transpose() + 0.1 * MatrixD::Identity(n, n);
  p.g = random_gaussian(n, 1, rng);
  p.b = random_gaussian(n, 1, rng);
  p.delta = rng.uniform(0.005, 0.05);
  const double s = p.b.dot(p.F.ldlt().solve(p.b));
  // |k| > 1: the boundary misses the trust region (B < 0); |k| < 1: it cuts it.
  p.c = rng.uniform(-2.0, 2.0) * std::sqrt(2.0 * p.delta * s);
  return p;
}

CpoDirection solve(const Problem& p, VectorD& x) {
  const VectorD xg = p.F.ldlt().solve(p.g), xb = p.F.ldlt().solve(p.b);
  const CpoDirection d = cpo_direction(CpoQuadratic{p.g.dot(xg), p.g.dot(xb), p.b.dot(xb)}, p.c, p.delta);
  x = d.coef_g * xg + d.coef_b * xb;
  return d;
}

TEST(CpoDirection, EqualsTheGeometricSolutionOnRandomProblemsInEveryCase) {
  Rng rng(1);
  std::map<CpoCase, int> seen;
  for (int trial = 0; trial < 2000; ++trial) {
    const Problem p = random_problem(trial % 2 ? 3 : 2, rng);
    VectorD x;
    const CpoDirection d = solve(p, x);
    const Solution oracle = geometric_solution(p);
    ++seen[d.kase];
    EXPECT_LT((x - oracle.x).norm(), 1e-7 * oracle.x.norm()) << "trial " << trial << " " << cpo_case_name(d.kase);
    // The case: recovery exactly when nothing is feasible; otherwise by the sign of c and whether the boundary
    // cuts the trust region.
    const CpoCase expected = oracle.infeasible       ? CpoCase::recovery
                             : p.c > 0.0            ? CpoCase::infeasible_reachable
                             : oracle.boundary_misses ? CpoCase::feasible_inactive
                                                      : CpoCase::feasible_active;
    EXPECT_EQ(d.kase, expected) << "trial " << trial;
    // Trust region respected; the linearised constraint met whenever it can be.
    // 1e-7: the bound is active on most cases, so x'Fx lands on 2 delta up to rounding, and an AVX2 build
    // rounds the same solve differently from an AVX-512 one (seen 1 ulp-scale excess at 1e-9).
    EXPECT_LE(0.5 * x.dot(p.F * x), p.delta * (1.0 + 1e-7)) << trial;
    if (!oracle.infeasible) {
      EXPECT_LE(p.c + p.b.dot(x), 1e-9) << trial;
    }
    // Dual feasibility and complementary slackness.
    EXPECT_GE(d.nu, 0.0);
    if (d.kase != CpoCase::recovery) {
      EXPECT_GT(d.lambda, 0.0);
      EXPECT_NEAR(d.nu * (p.c + p.b.dot(x)), 0.0, 1e-9 * (1.0 + d.nu));
      EXPECT_NEAR(0.5 * x.dot(p.F * x), p.delta, 1e-9);  // g != 0: the KL bound is active
    }
  }
  for (CpoCase c : {CpoCase::recovery, CpoCase::infeasible_reachable, CpoCase::feasible_active,
                    CpoCase::feasible_inactive})
    EXPECT_GT(seen[c], 100) << cpo_case_name(c);
}

// Brute force in 2-D: a dense polar grid over the trust-region ellipse. No feasible grid point beats the CPO step,
// and in recovery none has a lower linearised cost.
TEST(CpoDirection, NoGridPointOfTheTrustRegionDoesBetter) {
  Rng rng(2);
  int checked_feasible = 0, checked_recovery = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Problem p = random_problem(2, rng);
    VectorD x;
    const CpoDirection d = solve(p, x);
    const Eigen::LLT<MatrixD> llt(p.F);
    const MatrixD Lt = MatrixD(llt.matrixL()).transpose();
    const double R = std::sqrt(2.0 * p.delta);
    constexpr double kInf = std::numeric_limits<double>::infinity();
    double best_objective = -kInf, best_cost = kInf;
    for (int ir = 1; ir <= 200; ++ir)
      for (int ia = 0; ia < 1000; ++ia) {
        const double rho = R * ir / 200.0, phi = 2.0 * M_PI * ia / 1000.0;
        const VectorD y = (VectorD(2) << rho * std::cos(phi), rho * std::sin(phi)).finished();
        const VectorD z = Lt.triangularView<Eigen::Upper>().solve(y);
        best_cost = std::min(best_cost, p.b.dot(z));
        if (p.c + p.b.dot(z) <= 0.0) best_objective = std::max(best_objective, p.g.dot(z));
      }
    const double scale = p.g.norm() * x.norm();
    if (d.kase == CpoCase::recovery) {
      EXPECT_LE(p.b.dot(x), best_cost + 1e-12 * scale) << trial;
      ++checked_recovery;
    } else {
      ASSERT_TRUE(std::isfinite(best_objective)) << "the grid found no feasible point, trial " << trial;
      EXPECT_GE(p.g.dot(x), best_objective - 1e-9 * scale) << trial;
      // ... and the grid comes close to it (the step is attainable, not an overestimate).
      EXPECT_LE(p.g.dot(x) - best_objective, 1e-2 * scale) << trial;
      ++checked_feasible;
    }
  }
  EXPECT_GT(checked_feasible, 10);
  EXPECT_GT(checked_recovery, 3);
}

TEST(CpoDirection, ClosedFormCasesOnADiagonalFisher) {
  Problem p;
  p.F = Eigen::Vector2d(2.0, 0.5).asDiagonal();
  p.g = Eigen::Vector2d(1.0, 1.0);
  p.b = Eigen::Vector2d(1.0, 0.0);
  p.delta = 0.02;
  // F^-1 g = (0.5, 2), q = 2.5; F^-1 b = (0.5, 0), r = 0.5, s = 0.5.
  VectorD x;
  p.c = -10.0;  // far inside: the TRPO step sqrt(2 delta / q) F^-1 g
  CpoDirection d = solve(p, x);
  EXPECT_EQ(d.kase, CpoCase::feasible_inactive);
  EXPECT_NEAR(d.lambda, std::sqrt(2.5 / 0.04), 1e-12);
  EXPECT_LT((x - std::sqrt(0.04 / 2.5) * Eigen::Vector2d(0.5, 2.0)).norm(), 1e-12);
  p.c = 10.0;  // far outside: the recovery step -sqrt(2 delta / s) F^-1 b
  d = solve(p, x);
  EXPECT_EQ(d.kase, CpoCase::recovery);
  EXPECT_EQ(d.lambda, 0.0);
  EXPECT_NEAR(d.nu, std::sqrt(0.04 / 0.5), 1e-12);
  EXPECT_LT((x - Eigen::Vector2d(-std::sqrt(0.04 / 0.5) * 0.5, 0.0)).norm(), 1e-12);
  // c = 0: the origin sits on the boundary and g pushes across it; the step slides along x1 = 0:
  // x = (0, sqrt(2 delta / F22)) = (0, sqrt(0.08)).
  p.c = 0.0;
  d = solve(p, x);
  EXPECT_EQ(d.kase, CpoCase::feasible_active);
  EXPECT_LT((x - Eigen::Vector2d(0.0, std::sqrt(0.08))).norm(), 1e-12);
  EXPECT_GT(d.nu, 0.0);
  // c slightly above 0: back to the boundary x1 = -c, the rest of the radius spent on x2.
  p.c = 0.05;
  d = solve(p, x);
  EXPECT_EQ(d.kase, CpoCase::infeasible_reachable);
  EXPECT_NEAR(x[0], -0.05, 1e-12);
  EXPECT_NEAR(x[1], std::sqrt((0.04 - 2.0 * 0.05 * 0.05) / 0.5), 1e-12);
}

TEST(CpoDirection, WithoutACostGradientAndOnBadInput) {
  const CpoQuadratic flat_cost{2.0, 0.0, 0.0};
  CpoDirection d = cpo_direction(flat_cost, -1.0, 0.01);
  EXPECT_EQ(d.kase, CpoCase::no_cost_gradient);
  EXPECT_NEAR(d.coef_g, std::sqrt(0.02 / 2.0), 1e-12);
  EXPECT_EQ(d.coef_b, 0.0);
  d = cpo_direction(flat_cost, 1.0, 0.01);  // violated, and no direction lowers the cost
  EXPECT_EQ(d.kase, CpoCase::recovery);
  EXPECT_EQ(d.coef_g, 0.0);
  EXPECT_EQ(d.coef_b, 0.0);
  EXPECT_THROW(cpo_direction(CpoQuadratic{1, 0, 1}, 0.0, 0.0), std::invalid_argument);
  EXPECT_THROW(cpo_direction(CpoQuadratic{-1, 0, 1}, 0.0, 0.01), std::invalid_argument);
  EXPECT_THROW(cpo_direction(CpoQuadratic{1, NAN, 1}, 0.0, 0.01), std::invalid_argument);
  EXPECT_THROW(cpo_direction(CpoQuadratic{1, 0, 1}, INFINITY, 0.01), std::invalid_argument);
}

// The float path CPO runs: F only through products, F^-1 g and F^-1 b by conjugate gradient, q / r / s and the
// step from the float helpers.
TEST(CpoDirection, FromConjugateGradientSolutionsInFloat) {
  Rng rng(3);
  int checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Problem p = random_problem(3, rng);
    const nn::Vector g = p.g.cast<float>(), b = p.b.cast<float>();
    const Eigen::MatrixXf F = p.F.cast<float>();
    auto fvp = [&](const nn::Vector& v, nn::Vector& out) { out.noalias() = F * v; };
    nn::Vector xg(3), xb(3), step(3);
    nn::CgWorkspace<float> ws(3);
    nn::CgConfig cfg;
    cfg.max_iterations = 10;
    cfg.tolerance = 1e-7;
    nn::conjugate_gradient(fvp, g, xg, ws, cfg);
    nn::conjugate_gradient(fvp, b, xb, ws, cfg);
    const CpoDirection d = cpo_direction(cpo_quadratic(g, b, xg, xb), p.c, p.delta);
    cpo_step(d, xg, xb, step);
    const Solution oracle = geometric_solution(p);
    if (oracle.x.norm() == 0.0) continue;
    EXPECT_LT((step.cast<double>() - oracle.x).norm(), 1e-3 * oracle.x.norm()) << trial;
    ++checked;
  }
  EXPECT_EQ(checked, 50);
  nn::Vector a(3), shorter(2);
  EXPECT_THROW(cpo_quadratic(a, a, a, shorter), std::invalid_argument);
}

// ------------------------------------------------------------------------------------------------
// Line search. The step is e1 in a 1-D parameter theta = fraction; fractions tried are 0.8^k.
// ------------------------------------------------------------------------------------------------
struct Synthetic {
  double reward_slope = 1.0, cost_slope = 0.0;
  double nan_above = 2.0;  // the surrogates are NaN for fractions above this
  SurrogateValues operator()(double f) const {
    SurrogateValues v;
    v.reward = reward_slope * f;
    v.cost = cost_slope * f;
    v.kl = f > nan_above ? NAN : f * f;  // KL(theta) = theta^2
    return v;
  }
};

constexpr SurrogateValues kBefore{0.0, 0.0, 0.0};
// 15 trials, each 0.8 of the last, inside a KL radius of 0.01 unless a test widens it.
constexpr LineSearchConfig kSearch{15, 0.8, 0.01};

TEST(CpoLineSearch, ShrinksUntilTheKlFitsAndTheRewardRises) {
  LineSearchConfig cfg = kSearch;
  cfg.max_kl = 0.1;  // f^2 <= 0.1: f <= 0.316, first at 0.8^6 = 0.262
  const LineSearchResult r = cpo_line_search(cfg, kBefore, -1.0, false, Synthetic{});
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(r.trials, 7);
  EXPECT_NEAR(r.fraction, std::pow(0.8, 6), 1e-12);
  EXPECT_NEAR(r.at.kl, std::pow(0.8, 12), 1e-12);
  // A rising cost within the slack -c = 0.3: 2 f <= 0.3, f <= 0.15, first at 0.8^9 = 0.134.
  Synthetic costly;
  costly.cost_slope = 2.0;
  const LineSearchResult rc = cpo_line_search(cfg, kBefore, -0.3, false, costly);
  EXPECT_TRUE(rc.accepted);
  EXPECT_NEAR(rc.fraction, std::pow(0.8, 9), 1e-12);
  // NaN surrogates for long steps are skipped like any rejected trial.
  Synthetic nan_far;
  nan_far.nan_above = 0.5;
  EXPECT_NEAR(cpo_line_search(cfg, kBefore, -1.0, false, nan_far).fraction, std::pow(0.8, 6), 1e-12);
}

TEST(CpoLineSearch, RejectsEverythingWhenTheRewardFallsOutsideRecovery) {
  Synthetic worse;
  worse.reward_slope = -1.0;
  const LineSearchResult r = cpo_line_search(kSearch, kBefore, -1.0, false, worse);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.fraction, 0.0);  // the caller puts theta_old back
  EXPECT_EQ(r.trials, 15);
  EXPECT_EQ(r.last_verdict, StepVerdict::reward_not_improved);
}

TEST(CpoLineSearch, InRecoveryAcceptsAFallingCostWhateverTheReward) {
  LineSearchConfig cfg = kSearch;
  cfg.max_kl = 0.1;
  Synthetic recovering;
  recovering.reward_slope = -1.0;
  recovering.cost_slope = -1.0;
  const LineSearchResult r = cpo_line_search(cfg, kBefore, 0.5, true, recovering);
  EXPECT_TRUE(r.accepted);
  EXPECT_NEAR(r.fraction, std::pow(0.8, 6), 1e-12);
  Synthetic not_recovering;
  not_recovering.cost_slope = 0.5;  // the reward rises but so does the cost: refused in recovery
  const LineSearchResult n = cpo_line_search(cfg, kBefore, 0.5, true, not_recovering);
  EXPECT_FALSE(n.accepted);
  EXPECT_EQ(n.last_verdict, StepVerdict::cost_not_decreased);
}

TEST(CpoLineSearch, JudgeStepNamesEachReason) {
  const SurrogateValues before{1.0, 2.0, 0.0};
  EXPECT_EQ(judge_step(before, {1.5, 2.0, 0.005}, -0.1, false, 0.01), StepVerdict::accepted);
  EXPECT_EQ(judge_step(before, {1.5, 2.0, 0.02}, -0.1, false, 0.01), StepVerdict::kl_too_large);
  EXPECT_EQ(judge_step(before, {1.0, 2.0, 0.005}, -0.1, false, 0.01), StepVerdict::reward_not_improved);
  EXPECT_EQ(judge_step(before, {1.5, 2.2, 0.005}, -0.1, false, 0.01), StepVerdict::cost_above_bound);
  EXPECT_EQ(judge_step(before, {1.5, 2.05, 0.005}, -0.1, false, 0.01), StepVerdict::accepted);  // within slack
  EXPECT_EQ(judge_step(before, {1.5, 2.0, 0.005}, 0.1, true, 0.01), StepVerdict::cost_not_decreased);
  EXPECT_EQ(judge_step(before, {0.5, 1.9, 0.005}, 0.1, true, 0.01), StepVerdict::accepted);
  EXPECT_EQ(judge_step(before, {NAN, 1.9, 0.005}, 0.1, true, 0.01), StepVerdict::not_finite);
  LineSearchConfig bad = kSearch;
  bad.decay = 1.0;
  EXPECT_THROW(cpo_line_search(bad, before, 0.0, false, Synthetic{}), std::invalid_argument);
}

}  // namespace
