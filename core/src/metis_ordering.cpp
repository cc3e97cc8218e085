// METIS through CHOLMOD's cholmod_metis (the same METIS that UMFPACK's ordering uses).
#include "metis_ordering.hpp"

#include <ssmkit/core/error.hpp>

#include <cholmod.h>

#include <algorithm>
#include <string>

namespace ssmkit::detail {

std::vector<int> metis_ordering(int n, const int* outer, const int* inner) {
  // The lower triangle of A + A^T, without the diagonal (METIS sees the graph only).
  std::vector<int> count(static_cast<std::size_t>(n) + 1, 0);
  for (int j = 0; j < n; ++j)
    for (int k = outer[j]; k < outer[j + 1]; ++k) {
      const int i = inner[k];
      if (i != j) ++count[static_cast<std::size_t>(std::min(i, j)) + 1];  // entry (max, min) in column min
    }
  std::vector<int> p(count.size(), 0);
  for (int j = 0; j < n; ++j) p[static_cast<std::size_t>(j) + 1] = p[static_cast<std::size_t>(j)] + count[static_cast<std::size_t>(j) + 1];
  std::vector<int> next(p.begin(), p.end() - 1), rows(static_cast<std::size_t>(p.back()));
  for (int j = 0; j < n; ++j)
    for (int k = outer[j]; k < outer[j + 1]; ++k) {
      const int i = inner[k];
      if (i != j) rows[static_cast<std::size_t>(next[static_cast<std::size_t>(std::min(i, j))]++)] = std::max(i, j);
    }
  // Each column sorted and without duplicates (a symmetric pattern gives every pair twice).
  int kept = 0;
  for (int j = 0; j < n; ++j) {
    const auto begin = rows.begin() + p[static_cast<std::size_t>(j)], end = rows.begin() + p[static_cast<std::size_t>(j) + 1];
    std::sort(begin, end);
    const int start = kept;
    for (auto it = begin; it != end; ++it)
      if (kept == start || rows[static_cast<std::size_t>(kept) - 1] != *it) rows[static_cast<std::size_t>(kept++)] = *it;
    p[static_cast<std::size_t>(j)] = start;
  }
  p[static_cast<std::size_t>(n)] = kept;
  rows.resize(static_cast<std::size_t>(kept));
  cholmod_common common{};
  cholmod_start(&common);
  common.print = 0;
  common.error_handler = nullptr;
  cholmod_sparse a{};
  a.nrow = a.ncol = static_cast<size_t>(n);
  a.nzmax = rows.size();
  a.p = p.data();
  a.i = rows.data();
  a.stype = -1;  // symmetric, lower triangle
  a.itype = CHOLMOD_INT;
  a.xtype = CHOLMOD_PATTERN;
  a.dtype = CHOLMOD_DOUBLE;
  a.sorted = 1;
  a.packed = 1;
  std::vector<int> order(static_cast<std::size_t>(n));
  const int ok = cholmod_metis(&a, nullptr, 0, 1, order.data(), &common);
  const int status = common.status;
  cholmod_finish(&common);
  if (!ok || status < CHOLMOD_OK)
    throw Error("METIS ordering (cholmod_metis) failed with CHOLMOD status " + std::to_string(status) +
                (status == CHOLMOD_NOT_INSTALLED ? " (CHOLMOD built without METIS)" : ""));
  return order;
}

}  // namespace ssmkit::detail
