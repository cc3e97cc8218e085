// Import and export of user models.
//  * M, C, K: Matrix Market coordinate files (field real or integer, symmetry general or
//    symmetric), 1-based indices. Duplicate entries are summed (the convention of MATLAB's and
//    SciPy's readers, and the meaning of an unassembled FE triplet list); a symmetric file holds
//    the lower triangle only (an upper-triangle entry is an error, not silently mirrored);
//    pattern, complex, hermitian, skew-symmetric and array files are rejected (M, C, K are real
//    and need values); NaN/Inf values are rejected; numbers may carry a leading '+'.
//  * Loads (read_matrix_market_vector): a dense Matrix Market array N x 1 file, or a coordinate
//    file with one column.
//  * Polynomial force coefficients (TensorForce), a documented sparse COO text format:
//        %ssmkit-tensor-force 1
//        % any number of comment lines starting with %
//        dof N
//        quadratic E2
//        i j k value            (E2 lines; 1-based, j <= k; value = symmetric T2(i,j,k))
//        cubic E3
//        i j k l value          (E3 lines; 1-based, j <= k <= l; value = symmetric T3(i,j,k,l))
//    f_i(x) = sum_{j,k} T2(i,j,k) x_j x_k + sum_{j,k,l} T3(i,j,k,l) x_j x_k x_l over all index
//    orders, as SSMTool's symmetric sparse tensors; non-canonical tuples are accepted and sorted.
//  * Mesh with nodal fields (mode shapes, deformed shapes) to VTK XML UnstructuredGrid (.vtu, ASCII).
// Every malformed file throws ssmkit::Error "file:line: field = value: expectation". Lines may
// end in CRLF. Memory is bounded by the file's length (a declared count is never reserved in
// full) and, for Matrix Market, by MatrixMarketOptions::max_dimension.
#pragma once

#include <ssmkit/core/tensor_force.hpp>
#include <ssmkit/fem/mesh.hpp>

#include <Eigen/SparseCore>

#include <istream>
#include <string>
#include <vector>

namespace ssmkit::fem {

void write_matrix_market(const std::string& path, const Eigen::SparseMatrix<double>& a, const std::string& comment = "");
/// What a Matrix Market file may declare. Reading costs about 6 bytes per row and per column
/// (column pointers, plus the row-major copy Eigen assembles through) even for an empty matrix
/// (0.8 GB for an empty 2^26 x 2^26), so a 40-byte size line could otherwise demand 25 GB.
struct MatrixMarketOptions {
  /// rows, cols <= this (1..2^31-1). 2^24 ~ 1.7e7 DOF costs at most ~0.2 GB before any entry;
  /// raise it for larger models.
  Eigen::Index max_dimension = Eigen::Index(1) << 24;
  void validate() const;
};

Eigen::SparseMatrix<double> read_matrix_market(const std::string& path, const MatrixMarketOptions& options = {});
/// The same from a stream; `source` names it in messages ("source:line").
Eigen::SparseMatrix<double> read_matrix_market(std::istream& in, const std::string& source,
                                               const MatrixMarketOptions& options = {});

/// A column vector (a load): a dense Matrix Market array file ("%%MatrixMarket matrix array
/// real|integer general", size line "rows 1", then one value a line, comments allowed) or a
/// coordinate file (read_matrix_market's rules) with one column. Same error style and limits.
Eigen::VectorXd read_matrix_market_vector(const std::string& path, const MatrixMarketOptions& options = {});
Eigen::VectorXd read_matrix_market_vector(std::istream& in, const std::string& source, const MatrixMarketOptions& options = {});

void write_tensor_force(const std::string& path, const TensorForce& force);
TensorForce read_tensor_force(const std::string& path);
/// The same from a stream; `source` names it in messages ("source:line"). dof <= 2^31 - 1.
TensorForce read_tensor_force(std::istream& in, const std::string& source);

/// One nodal field of a .vtu file: values per full DOF (node-major, `components` per node).
struct NodalField {
  std::string name;
  Eigen::VectorXd values;
};

/// Writes nodes, cells (2 nodes: VTK_LINE, 3: VTK_TRIANGLE; solids in their VTK order: 4
/// VTK_TETRA, 10 VTK_QUADRATIC_TETRA, 8 VTK_HEXAHEDRON, 20 VTK_QUADRATIC_HEXAHEDRON, 27
/// VTK_TRIQUADRATIC_HEXAHEDRON) and, per field, a 3-vector
/// "displacement" array built from the components named u, v, w (missing ones are 0) plus a
/// scalar array per remaining component (rotations), named "<field>_<component>".
void write_vtu(const std::string& path, const Mesh& mesh, const std::vector<std::string>& components,
               const std::vector<NodalField>& fields);

}  // namespace ssmkit::fem
