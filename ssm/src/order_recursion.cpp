// The order recursion (order_recursion.hpp): enumeration, kept sets, grouping by shift, the
// solves on lanes, the tables and the conjugates, written once for every SSM pipeline.
#include "order_recursion.hpp"

#include <ssmkit/core/lanes.hpp>

#include <algorithm>
#include <cmath>

namespace ssmkit::ssm::detail {

std::string multi_index_text(std::span<const int> m) {
  std::string s = "(";
  for (std::size_t j = 0; j < m.size(); ++j) {
    if (j) s += ',';
    s += std::to_string(m[j]);
  }
  return s + ")";
}

std::vector<int> kept_directions(cd s, const Eigen::VectorXcd& lambda, ParametrizationStyle style, double tolerance) {
  std::vector<int> J;
  for (int j = 0; j < static_cast<int>(lambda.size()); ++j)
    if (style == ParametrizationStyle::graph || std::abs(s - lambda(j)) <= tolerance * std::abs(lambda(j))) J.push_back(j);
  return J;
}

cd eigenvalue_combination(std::span<const int> m, const Eigen::VectorXcd& lambda) {
  cd L = 0;
  for (int j = 0; j < static_cast<int>(lambda.size()); ++j) L += static_cast<double>(m[static_cast<std::size_t>(j)]) * lambda(j);
  return L;
}

void store_solution(const CoefficientTable& table, Eigen::Index column, const Equation& equation, cd shift,
                    const CohomologicalSolution& solution, Eigen::Index a, const Eigen::MatrixXcd* phi) {
  table.w->col(column) = solution.w.col(a);
  if (!table.u) {
    for (std::size_t q = 0; q < equation.J.size(); ++q) (*table.R)(equation.J[q], column) = solution.r(static_cast<Eigen::Index>(q), a);
    return;
  }
  Eigen::VectorXcd u = equation.mu_x.size() > 0 ? Eigen::VectorXcd(shift * table.w->col(column) + equation.mu_x)
                                                : Eigen::VectorXcd(shift * table.w->col(column));
  for (std::size_t q = 0; q < equation.J.size(); ++q) {
    const cd r = solution.r(static_cast<Eigen::Index>(q), a);
    (*table.R)(equation.J[q], column) = r;
    u += r * phi->col(equation.J[q]);
  }
  table.u->col(column) = u;
}

void keep_worst(std::vector<ShiftReport>& reports, std::size_t keep) {
  std::sort(reports.begin(), reports.end(), [](const ShiftReport& a, const ShiftReport& b) { return a.backward_error > b.backward_error; });
  if (reports.size() > keep) reports.resize(keep);
}

void LevelOutcome::report(const MultiIndexSet& set, std::vector<ShiftReport>& out) const {
  for (std::size_t g = 0; g < groups.size(); ++g) {
    const Equation& lead = equations[groups[g].front()];
    out.push_back({lead.shift, set.multi_index(lead.index), lead.J, solutions[g].backward_error, solutions[g].schur_rcond});
  }
}

namespace {

/// Indices of equations grouped by (kept set J, shift): h and g share a group when their J are
/// equal and |shift_h - shift_g| <= 1e-13 max(floor, |shift_g|). One factorisation and one block
/// solve serve a group.
std::vector<std::vector<std::size_t>> group_by_shift(const std::vector<Equation>& items, double floor) {
  std::vector<std::vector<std::size_t>> groups;
  std::vector<bool> done(items.size(), false);
  for (std::size_t g = 0; g < items.size(); ++g) {
    if (done[g]) continue;
    std::vector<std::size_t> group;
    for (std::size_t h = g; h < items.size(); ++h)
      if (!done[h] && items[h].J == items[g].J &&
          std::abs(items[h].shift - items[g].shift) <= 1e-13 * std::max(floor, std::abs(items[g].shift))) {
        group.push_back(h);
        done[h] = true;
      }
    groups.push_back(std::move(group));
  }
  return groups;
}

/// The equations of one level: each multi-index's tables, without the conjugates of the solved
/// ones, with shift and kept set, then their right-hand sides (assemble, one multi-index at a time).
std::vector<Equation> equations_of(const RecursionSetup& setup, RecursionProblem& problem, const std::vector<Eigen::Index>& indices) {
  const MultiIndexSet& set = *setup.set;
  std::vector<Equation> equations;
  std::vector<int> tables;
  for (const Eigen::Index i : indices) {
    problem.tables_of(i, tables);
    if (tables.empty()) continue;
    const auto m = set.exponents(i);
    const cd lambda_m = eigenvalue_combination(m, setup.lambda);
    const Eigen::Index ci = setup.conjugate_index.empty() ? i : setup.conjugate_index[static_cast<std::size_t>(i)];
    const std::size_t first = equations.size();
    for (const int t : tables) {
      const CoefficientTable& table = setup.tables[static_cast<std::size_t>(t)];
      const int ct = table.conjugate;
      const bool mirrored = setup.conjugate_symmetry && ct >= 0 && (ci != i || ct != t);
      if (mirrored && (ci < i || (ci == i && t < ct))) continue;  // filled as the conjugate of its partner
      Equation e;
      e.index = i;
      e.table = t;
      e.harmonic = table.harmonic;
      for (std::size_t v = 0; v < setup.phase_harmonics.size(); ++v)
        e.harmonic += setup.phase_harmonics[v] * m[static_cast<std::size_t>(setup.lambda.size()) + v];
      e.shift = lambda_m + cd(0, e.harmonic * (table.omega > 0 ? table.omega : setup.omega));
      if (i != 0 || e.harmonic != 0)
        e.J = kept_directions(lambda_m + cd(0, e.harmonic * setup.omega_reference), setup.lambda, setup.style,
                              setup.normal_form_tolerance);
      if (mirrored) {
        e.mirror = ci;
        e.mirror_table = ct;
      }
      equations.push_back(std::move(e));
    }
    problem.assemble(std::span<Equation>(equations).subspan(first));
  }
  return equations;
}

}  // namespace

void solve_order_by_order(RecursionSetup& setup, RecursionProblem& problem, CohomologicalSolver& solver) {
  for (int l = 0; l < problem.levels(); ++l) {
    problem.begin_level(l);
    LevelOutcome out;
    out.equations = equations_of(setup, problem, problem.level(l));
    if (solver.groups_shifts()) {
      out.groups = group_by_shift(out.equations, setup.shift_floor);
    } else {
      for (std::size_t e = 0; e < out.equations.size(); ++e) out.groups.push_back({e});
    }
    // The groups are independent (their right-hand sides come from lower levels only): each
    // lane takes the next group; the solutions land in group order whatever the lanes.
    out.lanes = solver.lanes(static_cast<int>(out.groups.size()), problem.held_mb());
    std::vector<bool> first(out.groups.size(), false);
    for (std::size_t g = 0; g < out.groups.size(); ++g) first[g] = solver.solve_first(out.equations[out.groups[g].front()].shift);
    for (std::size_t g = 0; g < out.groups.size(); ++g) solver.plan_group(out.equations[out.groups[g].front()]);
    // The lanes' tasks: a chain of groups (solver.chain) or one group, in the order of their first groups.
    std::vector<std::vector<std::size_t>> tasks;
    std::vector<bool> task_first;
    {
      std::vector<std::pair<int, std::size_t>> open;  // chain key -> its task
      for (std::size_t g = 0; g < out.groups.size(); ++g) {
        const int key = solver.chain(out.equations[out.groups[g].front()]);
        auto it = std::find_if(open.begin(), open.end(), [&](const auto& o) { return key >= 0 && o.first == key; });
        if (it == open.end()) {
          if (key >= 0) open.emplace_back(key, tasks.size());
          tasks.push_back({g});
          task_first.push_back(first[g]);
        } else {
          tasks[it->second].push_back(g);
          if (first[g]) task_first[it->second] = true;
        }
      }
    }
    out.lanes = std::min<int>(out.lanes, static_cast<int>(std::max<std::size_t>(tasks.size(), 1)));
    out.solutions.resize(out.groups.size());
    run_on_lanes(out.lanes, tasks.size(), task_first, [&](std::size_t t, int lane) {
      for (const std::size_t g : tasks[t]) {
        std::vector<const Equation*> group;
        for (const std::size_t e : out.groups[g]) group.push_back(&out.equations[e]);
        out.solutions[g] = solver.solve(group, problem.describe(*group.front()), lane);
      }
    });
    for (std::size_t g = 0; g < out.groups.size(); ++g) {
      const CohomologicalSolution& solution = out.solutions[g];
      const cd shift = out.equations[out.groups[g].front()].shift;  // the shift the group was solved at
      out.max_backward_error = std::max(out.max_backward_error, solution.backward_error);
      out.max_steps = std::max(out.max_steps, solution.steps);
      for (std::size_t a = 0; a < out.groups[g].size(); ++a) {
        const Equation& e = out.equations[out.groups[g][a]];
        store_solution(setup.tables[static_cast<std::size_t>(e.table)], e.index, e, shift, solution, static_cast<Eigen::Index>(a), setup.phi);
      }
    }
    // The conjugates: (conj m, -h) = conj((m, h)), its R rows permuted by conj j.
    for (const Equation& e : out.equations) {
      if (e.mirror < 0) continue;
      const CoefficientTable& from = setup.tables[static_cast<std::size_t>(e.table)];
      const CoefficientTable& to = setup.tables[static_cast<std::size_t>(e.mirror_table)];
      to.w->col(e.mirror) = from.w->col(e.index).conjugate();
      if (to.u) to.u->col(e.mirror) = from.u->col(e.index).conjugate();
      for (Eigen::Index j = 0; j < from.R->rows(); ++j) {
        const Eigen::Index cj = setup.conjugate_row.empty() ? j : setup.conjugate_row[static_cast<std::size_t>(j)];
        (*to.R)(cj, e.mirror) = std::conj((*from.R)(j, e.index));
      }
    }
    problem.end_level(l, out);
  }
}

}  // namespace ssmkit::ssm::detail
