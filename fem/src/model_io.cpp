#include <ssmkit/fem/model_io.hpp>

#include <ssmkit/core/error.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <limits>
#include <string_view>
#include <utility>

namespace ssmkit::fem {

namespace {

std::ofstream open_out(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw Error("output file", path, "need a writable path");
  out.precision(17);
  return out;
}

std::ifstream open_in(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("input file", path, "need a readable file");
  return in;
}

constexpr std::size_t kQuoted = 60;  // characters of a line or word quoted in a message

std::string quoted(std::string_view text) {
  std::string s = "'";
  s.append(text.substr(0, kQuoted));
  if (text.size() > kQuoted) s.append("...");
  return s + "'";
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// A number converted in full ("0.5" is not an integer). A leading '+' is accepted, as C's strtod
// and Fortran writers produce it; from_chars alone would reject it.
template <class T>
std::errc parse_number(std::string_view token, T& value) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '+' && token[1] != '-') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, value);
  if (ec != std::errc()) return ec;
  return ptr == end ? std::errc() : std::errc::invalid_argument;
}

// Lines of a text input with their numbers; every failure names "source:line: field".
class LineReader {
 public:
  LineReader(std::istream& in, const std::string& source) : in_(in), source_(source) {}

  // The next line, whatever it holds (the header); false at end of input.
  bool next_line() {
    if (!std::getline(in_, text_)) {
      at_end_ = true;
      ++line_;
      text_.clear();
      return false;
    }
    ++line_;
    if (!text_.empty() && text_.back() == '\r') text_.pop_back();  // CRLF
    return true;
  }

  // The next line that is neither blank nor a comment (first non-blank character '%').
  bool next_data_line() {
    while (next_line()) {
      const auto first = std::find_if_not(text_.begin(), text_.end(), is_blank);
      if (first != text_.end() && *first != '%') return true;
    }
    return false;
  }

  // The whitespace-separated words of the current line; at most max + 1 (enough to tell "too many").
  std::vector<std::string_view> words(std::size_t max) const {
    std::vector<std::string_view> out;
    const std::string_view t(text_);
    std::size_t p = 0;
    while (out.size() <= max) {
      while (p < t.size() && is_blank(t[p])) ++p;
      if (p == t.size()) break;
      std::size_t q = p;
      while (q < t.size() && !is_blank(t[q])) ++q;
      out.push_back(t.substr(p, q - p));
      p = q;
    }
    return out;
  }

  long integer(std::string_view token, const std::string& field, const std::string& expected = "need an integer") const {
    long value = 0;
    if (parse_number(token, value) != std::errc()) fail(field, quoted(token), expected);
    return value;
  }

  double real(std::string_view token, const std::string& field) const {
    double value = 0;
    const std::errc ec = parse_number(token, value);
    if (ec == std::errc::result_out_of_range) fail(field, quoted(token), "need a finite number within double range");
    if (ec != std::errc()) fail(field, quoted(token), "need a number");
    if (!std::isfinite(value)) fail(field, quoted(token), "need a finite number (NaN and Inf are not model data)");
    return value;
  }

  // Throws "source:line: field = value: expected", quoting the line when the value is only part of it.
  [[noreturn]] void fail(const std::string& field, const std::string& value, const std::string& expected) const {
    std::string context;
    if (!at_end_ && value != quoted(text_)) context = " (line " + quoted(text_) + ")";
    throw Error(source_ + ":" + std::to_string(line_) + ": " + field, value, expected + context);
  }

  long line() const { return line_; }
  const std::string& text() const { return text_; }

 private:
  std::istream& in_;
  const std::string& source_;
  std::string text_;
  long line_ = 0;
  bool at_end_ = false;
};

constexpr long kMaxIndex = std::numeric_limits<int>::max();  // 32-bit sparse and tensor indices

std::string lower(std::string_view word) {
  std::string s(word);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

void write_matrix_market(const std::string& path, const Eigen::SparseMatrix<double>& a, const std::string& comment) {
  std::ofstream out = open_out(path);
  out << "%%MatrixMarket matrix coordinate real general\n";
  if (!comment.empty()) out << "% " << comment << '\n';
  out << a.rows() << ' ' << a.cols() << ' ' << a.nonZeros() << '\n';
  for (Eigen::Index j = 0; j < a.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it)
      out << it.row() + 1 << ' ' << it.col() + 1 << ' ' << it.value() << '\n';
  if (!out) throw Error("output file", path, "write failed");
}

void MatrixMarketOptions::validate() const {
  require(max_dimension >= 1 && max_dimension <= kMaxIndex, "MatrixMarketOptions.max_dimension", max_dimension,
          "need 1 <= max_dimension <= 2^31 - 1 (32-bit sparse indices)");
}

Eigen::SparseMatrix<double> read_matrix_market(const std::string& path, const MatrixMarketOptions& options) {
  std::ifstream in = open_in(path);
  return read_matrix_market(in, path, options);
}

Eigen::SparseMatrix<double> read_matrix_market(std::istream& in, const std::string& source, const MatrixMarketOptions& options) {
  options.validate();
  LineReader r(in, source);
  const std::string header = "need '%%MatrixMarket matrix coordinate real|integer general|symmetric'";
  if (!r.next_line()) r.fail("header", "(empty file)", header);
  const auto head = r.words(5);
  if (head.empty() || head[0] != "%%MatrixMarket") r.fail("header", quoted(r.text()), header);
  if (head.size() != 5) r.fail("header", quoted(r.text()), "need 5 words: " + header);
  if (lower(head[1]) != "matrix") r.fail("object", quoted(head[1]), "need matrix");
  if (lower(head[2]) != "coordinate") r.fail("format", quoted(head[2]), "need coordinate (dense 'array' files are not read)");
  const std::string field = lower(head[3]), symmetry = lower(head[4]);
  if (field != "real" && field != "integer")
    r.fail("field", quoted(head[3]),
           field == "pattern" ? "need real or integer: a pattern file holds no values, and M, C, K need them"
                              : "need real or integer: M, C, K are real matrices");
  if (symmetry != "general" && symmetry != "symmetric")
    r.fail("symmetry", quoted(head[4]), "need general or symmetric (hermitian and skew-symmetric are not read)");
  const bool symmetric = symmetry == "symmetric", integer = field == "integer";

  const std::string on_size_line = "need an integer on the size line 'rows cols entries' (which follows the header)";
  if (!r.next_data_line()) r.fail("size line", "(end of file)", "need 'rows cols entries' after the header");
  const auto size = r.words(3);
  if (size.size() != 3) r.fail("size line", quoted(r.text()), "need 3 integers 'rows cols entries'");
  const long rows = r.integer(size[0], "rows", on_size_line), cols = r.integer(size[1], "cols", on_size_line);
  const long entries = r.integer(size[2], "entries", on_size_line);
  const std::string max = std::to_string(options.max_dimension);
  for (const auto& [name, value] : {std::pair{"rows", rows}, std::pair{"cols", cols}}) {
    if (value < 1) r.fail(name, std::to_string(value), "need a positive size (>= 1)");
    if (value > options.max_dimension)
      r.fail(name, std::to_string(value), "need <= " + max + " (MatrixMarketOptions::max_dimension; 32-bit indices allow up to 2^31 - 1)");
  }
  if (entries < 0) r.fail("entries", std::to_string(entries), "need a count >= 0");
  if (symmetric && rows != cols) r.fail("cols", std::to_string(cols), "need a square matrix (rows == cols) in a symmetric file");
  const long size_line = r.line();
  const std::string declared = " (declared on line " + std::to_string(size_line) + ")";

  std::vector<Eigen::Triplet<double>> triplets;
  // The declared count is not trusted for the reservation: memory follows the lines actually read.
  triplets.reserve(static_cast<std::size_t>(std::min<long>(entries, 1L << 16)));
  for (long e = 0; e < entries; ++e) {
    const std::string entry = "entry " + std::to_string(e + 1);
    if (!r.next_data_line())
      r.fail(entry, "(end of file)", "need " + std::to_string(entries) + " entries, found " + std::to_string(e) + declared);
    const auto w = r.words(3);
    if (w.size() != 3) r.fail(entry, quoted(r.text()), "need 3 fields 'row col value'");
    const long i = r.integer(w[0], "row"), j = r.integer(w[1], "col");
    const double v = r.real(w[2], "value");
    if (i < 1 || i > rows) r.fail("row", std::to_string(i), "need 1 <= row <= " + std::to_string(rows));
    if (j < 1 || j > cols) r.fail("col", std::to_string(j), "need 1 <= col <= " + std::to_string(cols));
    if (integer && v != std::floor(v)) r.fail("value", quoted(w[2]), "need an integer in an 'integer' file");
    if (symmetric && j > i)
      r.fail("col", std::to_string(j), "need col <= row = " + std::to_string(i) + " in a symmetric file (lower triangle only)");
    triplets.emplace_back(i - 1, j - 1, v);
    if (symmetric && i != j) triplets.emplace_back(j - 1, i - 1, v);
  }
  if (r.next_data_line())
    r.fail("entry " + std::to_string(entries + 1), quoted(r.text()), "need exactly " + std::to_string(entries) + " entries" + declared);
  Eigen::SparseMatrix<double> a(rows, cols);
  a.setFromTriplets(triplets.begin(), triplets.end());  // duplicates are summed
  return a;
}

Eigen::VectorXd read_matrix_market_vector(const std::string& path, const MatrixMarketOptions& options) {
  std::ifstream in = open_in(path);
  return read_matrix_market_vector(in, path, options);
}

Eigen::VectorXd read_matrix_market_vector(std::istream& in, const std::string& source, const MatrixMarketOptions& options) {
  options.validate();
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::istringstream lines(text);
  LineReader r(lines, source);
  const std::string header = "need '%%MatrixMarket matrix array real|integer general' or a coordinate file";
  const bool array = r.next_line() && [&] {
    const auto head = r.words(5);
    return head.size() >= 3 && head[0] == "%%MatrixMarket" && lower(head[2]) == "array";
  }();
  if (!array) {  // a coordinate file: the matrix reader's checks, then one column
    std::istringstream again(text);
    const Eigen::SparseMatrix<double> a = read_matrix_market(again, source, options);
    if (a.cols() != 1)
      throw Error(source + ": cols", std::to_string(a.cols()), "need 1 column (a vector: " + std::to_string(a.rows()) + " x 1)");
    return Eigen::VectorXd(a.col(0));
  }
  const auto head = r.words(5);
  if (head.size() != 5) r.fail("header", quoted(r.text()), "need 5 words: " + header);
  if (lower(head[1]) != "matrix") r.fail("object", quoted(head[1]), "need matrix");
  const std::string field = lower(head[3]);
  if (field != "real" && field != "integer") r.fail("field", quoted(head[3]), "need real or integer: a load is a real vector");
  if (lower(head[4]) != "general") r.fail("symmetry", quoted(head[4]), "need general (a vector has no symmetry)");
  const std::string on_size_line = "need an integer on the size line 'rows cols' (which follows the header)";
  if (!r.next_data_line()) r.fail("size line", "(end of file)", "need 'rows cols' after the header");
  const auto size = r.words(2);
  if (size.size() != 2) r.fail("size line", quoted(r.text()), "need 2 integers 'rows cols' (an array file)");
  const long rows = r.integer(size[0], "rows", on_size_line), cols = r.integer(size[1], "cols", on_size_line);
  if (rows < 1) r.fail("rows", std::to_string(rows), "need a positive size (>= 1)");
  if (rows > options.max_dimension)
    r.fail("rows", std::to_string(rows), "need <= " + std::to_string(options.max_dimension) + " (MatrixMarketOptions::max_dimension)");
  if (cols != 1) r.fail("cols", std::to_string(cols), "need 1 column (a vector)");
  const std::string declared = " (declared on line " + std::to_string(r.line()) + ")";
  std::vector<double> values;  // grown as read: the declared count is not trusted for memory
  values.reserve(static_cast<std::size_t>(std::min<long>(rows, 1L << 16)));
  for (long e = 0; e < rows; ++e) {
    const std::string entry = "entry " + std::to_string(e + 1);
    if (!r.next_data_line())
      r.fail(entry, "(end of file)", "need " + std::to_string(rows) + " values, found " + std::to_string(e) + declared);
    const auto w = r.words(1);
    if (w.size() != 1) r.fail(entry, quoted(r.text()), "need one value a line");
    const double v = r.real(w[0], "value");
    if (field == "integer" && v != std::floor(v)) r.fail("value", quoted(w[0]), "need an integer in an 'integer' file");
    values.push_back(v);
  }
  if (r.next_data_line()) r.fail("entry " + std::to_string(rows + 1), quoted(r.text()), "need exactly " + std::to_string(rows) + " values" + declared);
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

void write_tensor_force(const std::string& path, const TensorForce& force) {
  std::ofstream out = open_out(path);
  out << "%ssmkit-tensor-force 1\n"
      << "% f_i(x) = sum T2(i,j,k) x_j x_k + sum T3(i,j,k,l) x_j x_k x_l over all index orders;\n"
      << "% canonical 1-based tuples j <= k (<= l), values of the symmetric tensors\n";
  out << "dof " << force.dof() << '\n';
  out << "quadratic " << force.quadratic_entries().size() << '\n';
  for (const auto& q : force.quadratic_entries()) out << q.i + 1 << ' ' << q.j + 1 << ' ' << q.k + 1 << ' ' << q.value << '\n';
  out << "cubic " << force.cubic_entries().size() << '\n';
  for (const auto& c : force.cubic_entries())
    out << c.i + 1 << ' ' << c.j + 1 << ' ' << c.k + 1 << ' ' << c.l + 1 << ' ' << c.value << '\n';
  if (!out) throw Error("output file", path, "write failed");
}

TensorForce read_tensor_force(const std::string& path) {
  std::ifstream in = open_in(path);
  return read_tensor_force(in, path);
}

TensorForce read_tensor_force(std::istream& in, const std::string& source) {
  LineReader r(in, source);
  const std::string header = "need the header '%ssmkit-tensor-force 1'";
  if (!r.next_line()) r.fail("header", "(empty file)", header);
  const auto head = r.words(2);
  if (head.size() != 2 || head[0] != "%ssmkit-tensor-force" || head[1] != "1") r.fail("header", quoted(r.text()), header);
  const auto section = [&](const std::string& name) {
    if (!r.next_data_line()) r.fail(name, "(end of file)", "need a line '" + name + " COUNT'");
    const auto w = r.words(2);
    if (w.size() != 2 || w[0] != name) r.fail(name, quoted(r.text()), "need a line '" + name + " COUNT'");
    const long count = r.integer(w[1], name, "need an integer count");
    if (count < 0) r.fail(name, std::to_string(count), "need a count >= 0");
    return count;
  };
  const long dof = section("dof");
  if (dof < 1 || dof > kMaxIndex) r.fail("dof", std::to_string(dof), "need dof >= 1 (and <= 2^31 - 1, 32-bit indices)");
  const std::string range = "need indices in 1.." + std::to_string(dof);
  const char* names[] = {"i", "j", "k", "l"};
  // Reads `count` entries of `indices` indices and a value; memory follows the lines actually read.
  const auto read_entries = [&](const std::string& kind, long count, std::size_t indices, auto&& add) {
    const std::string declared = " (declared on line " + std::to_string(r.line()) + ")";
    const std::string form = indices == 3 ? "'i j k value'" : "'i j k l value'";
    for (long e = 0; e < count; ++e) {
      const std::string entry = kind + " entry " + std::to_string(e + 1);
      if (!r.next_data_line())
        r.fail(entry, "(end of file)",
               "need " + std::to_string(count) + " " + kind + " entries, found " + std::to_string(e) + declared);
      const auto w = r.words(indices + 1);
      if (w.size() != indices + 1) r.fail(entry, quoted(r.text()), "need " + std::to_string(indices + 1) + " fields " + form);
      std::array<int, 4> index{};
      for (std::size_t m = 0; m < indices; ++m) {
        const long v = r.integer(w[m], names[m]);
        if (v < 1 || v > dof) r.fail(names[m], std::to_string(v), range);
        index[m] = static_cast<int>(v - 1);
      }
      add(index, r.real(w[indices], "value"));
    }
  };
  std::vector<QuadraticEntry> quadratic;
  read_entries("quadratic", section("quadratic"), 3,
               [&](const std::array<int, 4>& x, double v) { quadratic.push_back({x[0], x[1], x[2], v}); });
  std::vector<CubicEntry> cubic;
  read_entries("cubic", section("cubic"), 4,
               [&](const std::array<int, 4>& x, double v) { cubic.push_back({x[0], x[1], x[2], x[3], v}); });
  if (r.next_data_line()) r.fail("end of file", quoted(r.text()), "need the end of the file after the cubic entries");
  return TensorForce(dof, std::move(quadratic), std::move(cubic));  // duplicate tuples are summed
}

void write_vtu(const std::string& path, const Mesh& mesh, const std::vector<std::string>& components,
               const std::vector<NodalField>& fields) {
  mesh.validate();
  const Eigen::Index nodes = mesh.node_count(), cells = mesh.element_count(), npe = mesh.connectivity.cols();
  const int dpn = static_cast<int>(components.size());
  // VTK cell types by nodes per element; the solids' node order is VTK's (solid_element.hpp)
  const int type = npe == 2 ? 3 : npe == 3 ? 5 : npe == 4 ? 10 : npe == 8 ? 12 : npe == 10 ? 24 : npe == 20 ? 25 : npe == 27 ? 29 : -1;
  require(type > 0, "write_vtu: nodes per element", npe,
          "need 2 (line), 3 (triangle), 4 or 10 (tetrahedron), 8, 20 or 27 (hexahedron)");
  for (const auto& f : fields)
    require(f.values.size() == nodes * dpn, "write_vtu: field " + f.name + " size", f.values.size(),
            "need node_count x components = " + std::to_string(nodes * dpn));
  std::ofstream out = open_out(path);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << nodes << "\" NumberOfCells=\"" << cells << "\">\n";
  out << "<PointData>\n";
  const auto find = [&](const char* name) {
    const auto it = std::find(components.begin(), components.end(), name);
    return it == components.end() ? -1 : static_cast<int>(it - components.begin());
  };
  const int translation[3] = {find("u"), find("v"), find("w")};
  for (const auto& f : fields) {
    out << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (Eigen::Index n = 0; n < nodes; ++n) {
      for (int c = 0; c < 3; ++c) out << (translation[c] < 0 ? 0.0 : f.values[n * dpn + translation[c]]) << (c < 2 ? ' ' : '\n');
    }
    out << "</DataArray>\n";
    for (int c = 0; c < dpn; ++c) {
      if (c == translation[0] || c == translation[1] || c == translation[2]) continue;
      out << "<DataArray type=\"Float64\" Name=\"" << f.name << '_' << components[c] << "\" format=\"ascii\">\n";
      for (Eigen::Index n = 0; n < nodes; ++n) out << f.values[n * dpn + c] << '\n';
      out << "</DataArray>\n";
    }
  }
  out << "</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (Eigen::Index n = 0; n < nodes; ++n) out << mesh.nodes(n, 0) << ' ' << mesh.nodes(n, 1) << ' ' << mesh.nodes(n, 2) << '\n';
  out << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (Eigen::Index e = 0; e < cells; ++e)
    for (Eigen::Index k = 0; k < npe; ++k) out << mesh.connectivity(e, k) << (k + 1 < npe ? ' ' : '\n');
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (Eigen::Index e = 0; e < cells; ++e) out << (e + 1) * npe << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (Eigen::Index e = 0; e < cells; ++e) out << type << '\n';
  out << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!out) throw Error("output file", path, "write failed");
}

}  // namespace ssmkit::fem
