// The input cases fuzzing the readers named (tests/fuzz): what each reader does with NaN/Inf, counts
// that do not match, indices out of range, duplicates, the upper triangle of a symmetric file,
// CRLF, empty files, missing size lines, unsupported fields, a leading '+', non-map YAML roots
// and bad actuator or damping keys. Every error names "file:line: field".
#include <ssmkit/core/error.hpp>
#include <ssmkit/fem/model_config.hpp>
#include <ssmkit/fem/model_io.hpp>

#include "../error_message.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>
#include <string>

namespace ssmkit::fem {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ssmkit::testing::error_of;

const std::string kGeneral = "%%MatrixMarket matrix coordinate real general\n";
const std::string kSymmetric = "%%MatrixMarket matrix coordinate real symmetric\n";

Eigen::SparseMatrix<double> matrix(const std::string& text, const MatrixMarketOptions& options = {}) {
  std::istringstream in(text);
  return read_matrix_market(in, "m.mtx", options);
}

TensorForce tensor(const std::string& text) {
  std::istringstream in(text);
  return read_tensor_force(in, "t.coo");
}

std::string matrix_error(const std::string& text) { return error_of([&] { matrix(text); }); }
std::string tensor_error(const std::string& text) { return error_of([&] { tensor(text); }); }
std::string config_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return error_of([&] { parse_model_config(text, "c.yaml", overrides); });
}

TEST(MatrixMarketCases, NonFiniteValuesAreRejected) {
  EXPECT_THAT(matrix_error(kGeneral + "2 2 2\n1 1 1\n2 2 nan\n"), AllOf(HasSubstr("m.mtx:4: value = 'nan'"), HasSubstr("finite")));
  EXPECT_THAT(matrix_error(kGeneral + "2 2 1\n1 1 -Inf\n"), AllOf(HasSubstr("m.mtx:3: value = '-Inf'"), HasSubstr("finite")));
  // beyond double range is not silently infinite
  EXPECT_THAT(matrix_error(kGeneral + "2 2 1\n1 1 1e999\n"), AllOf(HasSubstr("m.mtx:3: value = '1e999'"), HasSubstr("double range")));
}

TEST(MatrixMarketCases, EntryCountMustMatchTheSizeLine) {
  EXPECT_THAT(matrix_error(kGeneral + "2 2 1\n1 1 1.0\n2 2 2.0\n"),
              AllOf(HasSubstr("m.mtx:4: entry 2 = '2 2 2.0'"), HasSubstr("exactly 1 entries (declared on line 2)")));
  EXPECT_THAT(matrix_error(kGeneral + "2 2 1000000000000\n1 1 1.0\n"),
              AllOf(HasSubstr("m.mtx:4: entry 2 = (end of file)"), HasSubstr("need 1000000000000 entries, found 1")));
}

TEST(MatrixMarketCases, IndicesOutOfRangeNameTheField) {
  EXPECT_THAT(matrix_error(kGeneral + "2 3 1\n1 4 1.0\n"), AllOf(HasSubstr("m.mtx:3: col = 4"), HasSubstr("1 <= col <= 3")));
  EXPECT_THAT(matrix_error(kGeneral + "2 3 1\n0 1 1.0\n"), AllOf(HasSubstr("m.mtx:3: row = 0"), HasSubstr("1 <= row <= 2")));
  EXPECT_THAT(matrix_error(kGeneral + "2 2 1\n1.0 1 1.0\n"), AllOf(HasSubstr("m.mtx:3: row = '1.0'"), HasSubstr("integer")));
}

// Duplicates are summed: MATLAB's and SciPy's readers assemble them so, and an unassembled FE
// triplet list means exactly that sum. 1 + 2 and 0.5 + 0.25 are exact in binary.
TEST(MatrixMarketCases, DuplicateEntriesAreSummed) {
  const auto a = matrix(kGeneral + "2 2 4\n1 1 1.0\n2 1 0.5\n1 1 2.0\n2 1 0.25\n");
  EXPECT_EQ(a.nonZeros(), 2);
  EXPECT_EQ(a.coeff(0, 0), 3.0);
  EXPECT_EQ(a.coeff(1, 0), 0.75);
  // in a symmetric file the summed lower entry is mirrored once
  const auto s = matrix(kSymmetric + "2 2 2\n2 1 0.5\n2 1 0.25\n");
  EXPECT_EQ(s.coeff(0, 1), 0.75);
  EXPECT_EQ(s.coeff(1, 0), 0.75);
}

TEST(MatrixMarketCases, UpperTriangleOfSymmetricFileIsRejected) {
  // Mirroring it would double (1, 2) if the writer also stored (2, 1): the format stores one triangle.
  EXPECT_THAT(matrix_error(kSymmetric + "2 2 2\n1 1 1.0\n1 2 1.0\n"),
              AllOf(HasSubstr("m.mtx:4: col = 2"), HasSubstr("col <= row = 1"), HasSubstr("lower triangle")));
}

TEST(MatrixMarketCases, CrlfLineEndingsReadAsLf) {
  const std::string lf = kGeneral + "% comment\n3 3 3\n1 1 1.5\n3 2 -2\n2 3 4e-3\n";
  std::string crlf;
  for (char c : lf) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const auto a = matrix(lf), b = matrix(crlf);
  EXPECT_EQ(b.nonZeros(), 3);
  EXPECT_EQ((Eigen::MatrixXd(a) - Eigen::MatrixXd(b)).norm(), 0.0);
  EXPECT_EQ(b.coeff(1, 2), 4e-3);
  // an error in a CRLF file quotes the line without the '\r'
  EXPECT_THAT(matrix_error(kGeneral + "2 2 1\r\n1 1 x\r\n"), HasSubstr("(line '1 1 x')"));
}

TEST(MatrixMarketCases, EmptyFileAndMissingSizeLine) {
  EXPECT_THAT(matrix_error(""), AllOf(HasSubstr("m.mtx:1: header = (empty file)"), HasSubstr("%%MatrixMarket")));
  EXPECT_THAT(matrix_error(kGeneral), HasSubstr("m.mtx:2: size line = (end of file)"));
  EXPECT_THAT(matrix_error(kGeneral + "% only comments\n\n"), HasSubstr("m.mtx:4: size line = (end of file)"));
  // entries straight after the header: the first one is taken for the size line and named so
  EXPECT_THAT(matrix_error(kGeneral + "1 1 4.0\n2 2 1.0\n"),
              AllOf(HasSubstr("m.mtx:2: entries = '4.0'"), HasSubstr("size line 'rows cols entries'")));
  EXPECT_THAT(matrix_error(kGeneral + "0 2 0\n"), AllOf(HasSubstr("m.mtx:2: rows = 0"), HasSubstr("positive size")));
}

TEST(MatrixMarketCases, PatternComplexAndHermitianAreRejectedByField) {
  EXPECT_THAT(matrix_error("%%MatrixMarket matrix coordinate pattern general\n2 2 1\n1 1\n"),
              AllOf(HasSubstr("m.mtx:1: field = 'pattern'"), HasSubstr("no values")));
  EXPECT_THAT(matrix_error("%%MatrixMarket matrix coordinate complex general\n2 2 1\n1 1 1 0\n"),
              AllOf(HasSubstr("m.mtx:1: field = 'complex'"), HasSubstr("real")));
  EXPECT_THAT(matrix_error("%%MatrixMarket matrix coordinate real hermitian\n2 2 1\n1 1 1\n"),
              AllOf(HasSubstr("m.mtx:1: symmetry = 'hermitian'"), HasSubstr("general or symmetric")));
  EXPECT_THAT(matrix_error("%%MatrixMarket matrix coordinate real skew-symmetric\n2 2 1\n2 1 1\n"),
              HasSubstr("m.mtx:1: symmetry = 'skew-symmetric'"));
  EXPECT_THAT(matrix_error("%%MatrixMarket matrix array real general\n2 2\n"), HasSubstr("m.mtx:1: format = 'array'"));
  // an integer file holds integers
  EXPECT_THAT(matrix_error("%%MatrixMarket matrix coordinate integer general\n2 2 1\n1 1 1.5\n"),
              AllOf(HasSubstr("m.mtx:3: value = '1.5'"), HasSubstr("integer")));
  EXPECT_EQ(matrix("%%MatrixMarket MATRIX Coordinate Integer General\n2 2 1\n2 1 -7\n").coeff(1, 0), -7.0);
}

TEST(MatrixMarketCases, LeadingPlusIsAccepted) {
  const auto a = matrix(kGeneral + "+2 2 +2\n+1 1 +1.5\n2 +2 -2.5E+00\n");
  EXPECT_EQ(a.rows(), 2);
  EXPECT_EQ(a.coeff(0, 0), 1.5);
  EXPECT_EQ(a.coeff(1, 1), -2.5);
  // but not a sign on a sign
  EXPECT_THAT(matrix_error(kGeneral + "2 2 1\n1 1 +-1\n"), HasSubstr("m.mtx:3: value = '+-1'"));
}

TEST(MatrixMarketCases, DeclaredSizeIsBounded) {
  // 2^31 - 1 columns alone would be 8 GB of column pointers for an empty matrix
  EXPECT_THAT(matrix_error(kGeneral + "2147483647 2 0\n"),
              AllOf(HasSubstr("m.mtx:2: rows = 2147483647"), HasSubstr("max_dimension")));
  EXPECT_THAT(matrix_error(kGeneral + "2 1000000000000 0\n"), HasSubstr("m.mtx:2: cols = 1000000000000"));
  MatrixMarketOptions small;
  small.max_dimension = 3;
  EXPECT_THAT(error_of([&] { matrix(kGeneral + "4 1 0\n", small); }), HasSubstr("rows = 4: need <= 3"));
  EXPECT_EQ(matrix(kGeneral + "3 1 0\n", small).rows(), 3);
  small.max_dimension = 0;
  EXPECT_THAT(error_of([&] { small.validate(); }), HasSubstr("max_dimension = 0"));
}

const std::string kTensorHeader = "%ssmkit-tensor-force 1\n";

TEST(TensorCooCases, BadEntriesNameLineAndField) {
  EXPECT_THAT(tensor_error(kTensorHeader + "dof 3\nquadratic 1\n1 2 3 nan\ncubic 0\n"),
              AllOf(HasSubstr("t.coo:4: value = 'nan'"), HasSubstr("finite")));
  EXPECT_THAT(tensor_error(kTensorHeader + "dof 3\nquadratic 0\ncubic 1\n1 2 3 3 inf\n"), HasSubstr("t.coo:5: value = 'inf'"));
  EXPECT_THAT(tensor_error(kTensorHeader + "dof 3\nquadratic 1\n1 2 4 0.5\ncubic 0\n"),
              AllOf(HasSubstr("t.coo:4: k = 4"), HasSubstr("indices in 1..3")));
  EXPECT_THAT(tensor_error(kTensorHeader + "dof 3\nquadratic 0\ncubic 0\n1 1 1 1 1\n"),
              AllOf(HasSubstr("t.coo:5: end of file = '1 1 1 1 1'"), HasSubstr("after the cubic entries")));
  EXPECT_THAT(tensor_error(kTensorHeader + "dof 3\nquadratic 1000000000000\n1 1 1 1\n"),
              AllOf(HasSubstr("t.coo:5: quadratic entry 2 = (end of file)"), HasSubstr("found 1 (declared on line 3)")));
  EXPECT_THAT(tensor_error(kTensorHeader + "dof 3\ncubic 0\n"), AllOf(HasSubstr("t.coo:3: quadratic = 'cubic 0'"), HasSubstr("quadratic COUNT")));
  EXPECT_THAT(tensor_error(kTensorHeader + "dof 3000000000\nquadratic 0\ncubic 0\n"), HasSubstr("t.coo:2: dof = 3000000000"));
  EXPECT_THAT(tensor_error(""), HasSubstr("t.coo:1: header = (empty file)"));
  EXPECT_THAT(tensor_error("%ssmkit-tensor-force 10\n"), HasSubstr("t.coo:1: header = '%ssmkit-tensor-force 10'"));
}

TEST(TensorCooCases, CrlfLeadingPlusAndDuplicates) {
  // duplicates of one symmetric tuple are summed: (1, 1, 2) and (1, 2, 1) are the same T2 entry
  const TensorForce t = tensor("%ssmkit-tensor-force 1\r\ndof 2\r\nquadratic 2\r\n1 1 2 +0.5\r\n1 2 1 0.25\r\ncubic 0\r\n");
  ASSERT_EQ(t.quadratic_entries().size(), 1u);
  EXPECT_EQ(t.quadratic_entries()[0].value, 0.75);
  // f_1 = 0.75 (x1 x2 + x2 x1) at x = (2, 3)
  EXPECT_EQ(t(Eigen::Vector2d(2, 3))[0], 0.75 * 2 * 2 * 3);
}

TEST(ModelConfigCases, RootMustBeANonEmptyMapping) {
  EXPECT_THAT(config_error(""), AllOf(HasSubstr("c.yaml:1: (root) = (empty)"), HasSubstr("{}")));
  EXPECT_THAT(config_error("# only a comment\n"), HasSubstr("c.yaml:1: (root) = (empty)"));
  EXPECT_THAT(config_error("- element\n- mesh\n"), AllOf(HasSubstr("c.yaml:1: (root) = [element, mesh]"), HasSubstr("mapping")));
  EXPECT_THAT(config_error("\n42\n"), HasSubstr("c.yaml:2: (root) = 42"));
  // an override cannot turn a scalar root into a section
  EXPECT_THAT(config_error("42\n", {"mesh.elements=3"}), HasSubstr("c.yaml:1: (root) = 42"));
  EXPECT_EQ(parse_model_config("{}", "c.yaml").mesh.elements, MeshConfig{}.elements);
}

TEST(ModelConfigCases, BadActuatorAndDampingKeysNameLineAndKey) {
  EXPECT_THAT(config_error("mesh: {elements: 4}\nactuators:\n  - {type: point, dir: w}\n"),
              AllOf(HasSubstr("c.yaml:3: actuators[0].dir = w"), HasSubstr("unknown key"), HasSubstr("direction")));
  EXPECT_THAT(config_error("actuators: {type: point}\n"), AllOf(HasSubstr("c.yaml:1: actuators = {type: point}"), HasSubstr("list")));
  EXPECT_THAT(config_error("actuators: [3]\n"), AllOf(HasSubstr("c.yaml:1: actuators[0] = 3"), HasSubstr("mapping")));
  EXPECT_THAT(config_error("actuators:\n  - {type: point, direction: phi}\n"),
              AllOf(HasSubstr("c.yaml:2: actuators[0].direction = phi"), HasSubstr("u, w, theta")));
  EXPECT_THAT(config_error("element: von_karman_beam\ndamping: {type: rayleigh, gamma: 0.1}\n"),
              AllOf(HasSubstr("c.yaml:2: damping.gamma = 0.1"), HasSubstr("unknown key"), HasSubstr("alpha")));
  EXPECT_THAT(config_error("damping:\n  type: viscous\n"), AllOf(HasSubstr("c.yaml:2: damping.type = viscous"), HasSubstr("rayleigh or none")));
  EXPECT_THAT(config_error("damping: 5\n"), AllOf(HasSubstr("c.yaml:1: damping = 5"), HasSubstr("mapping")));
  EXPECT_THAT(config_error("damping:\n  alpha: .nan\n"), AllOf(HasSubstr("c.yaml:2: damping.alpha = nan"), HasSubstr(">= 0")));
  // an override is named as such, not by a line of the file
  EXPECT_THAT(config_error("damping: {beta: 0}\n", {"damping.beta=-1"}), HasSubstr("c.yaml (--set): damping.beta = -1"));
}

TEST(ModelConfigCases, KeysAndValuesOfEveryShape) {
  EXPECT_THAT(config_error("mesh: {[elements]: 3}\n"), AllOf(HasSubstr("c.yaml:1: mesh = [elements]"), HasSubstr("plain keys")));
  EXPECT_THAT(config_error("mesh: {elements: 3\n"), HasSubstr("c.yaml:2: YAML = (unparsable)"));
  // CRLF and a leading '+' read as usual
  const ModelConfig c = parse_model_config("element: von_karman_beam\r\nmesh: {elements: +5}\r\nmaterial:\r\n  density: +7850\r\n", "c.yaml");
  EXPECT_EQ(c.mesh.elements, 5);
  EXPECT_EQ(c.material.density, 7850.0);
  EXPECT_EQ(c.origins.at("material.density"), "c.yaml:4");
  // an alias bomb (8^8 scalars when expanded) is quoted in a few dozen characters, not expanded
  std::string bomb = "geometry:\n  - &a [x, x, x, x, x, x, x, x]\n";
  for (char n = 'b'; n <= 'h'; ++n) {
    const std::string prev(1, static_cast<char>(n - 1));
    bomb += std::string("  - &") + n + " [*" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" + prev + ", *" +
            prev + ", *" + prev + "]\n";
  }
  const std::string message = config_error(bomb);
  EXPECT_THAT(message, AllOf(HasSubstr("c.yaml:2: geometry = [[x, x"), HasSubstr("...")));
  EXPECT_LT(message.size(), 400u);
}

}  // namespace
}  // namespace ssmkit::fem
