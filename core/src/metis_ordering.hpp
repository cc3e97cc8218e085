// A METIS nested-dissection ordering of a sparse pattern, through SuiteSparse (cholmod_metis),
// for backends that take an ordering from the caller (MUMPS: Debian builds it without METIS).
#pragma once

#include <vector>

namespace ssmkit::detail {

/// The fill-reducing order of the symmetric pattern A + A^T of an n x n CSC pattern (outer:
/// n + 1 column pointers, inner: row indices): order[k] = the variable eliminated k-th, 0-based,
/// postordered. Throws ssmkit::Error when CHOLMOD has no METIS or the ordering fails.
std::vector<int> metis_ordering(int n, const int* outer, const int* inner);

}  // namespace ssmkit::detail
