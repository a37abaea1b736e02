// The TetGen .node + .ele reader (see mesh_io.hpp).
#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/details/mesh_io_detail.hpp>

#include <cmath>
#include <istream>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bbfem {
namespace {

using namespace mesh_io_detail;

constexpr long long kIntMax = std::numeric_limits<int>::max();

const char* const kAxis[] = {"x", "y", "z"};

// One of the two files: its tokens, its name, and the line-oriented reading
// TetGen's files call for (every entry on one line, nothing after it).
class LineFile {
 public:
  LineFile(std::string_view text, const std::string& source) : tokens_(text), source_(source) {}

  [[noreturn]] void fail(LineNumber line, const std::string& what) const {
    fail_at(source_, line, what);
  }

  Tokenizer& tokens() { return tokens_; }
  const std::string& source() const { return source_; }

  // The next token if it is on `line`, else an empty token.
  Token on_line(LineNumber line) {
    const Token token = tokens_.peek();
    if (token.at_end() || token.line != line) return {{}, line};
    return tokens_.next();
  }

  // The `fields` tokens after `first` on its line, passed to field(k, token);
  // fewer, or more, is an error naming `what` and its `layout`.
  template <class What, class Field>
  void entry(const Token& first, long long fields, const What& what, const std::string& layout,
             Field&& field) {
    for (long long k = 0; k < fields; ++k) {
      const Token token = on_line(first.line);
      if (token.at_end())
        fail(first.line, what() + " has " + plural(k + 1, "field", "fields") + ", expected " +
                             std::to_string(fields + 1) + " (" + layout + ")");
      field(k, token);
    }
    const Token extra = on_line(first.line);
    if (!extra.at_end())
      fail(first.line, "unexpected " + quoted(extra.text) + " after the " +
                           std::to_string(fields + 1) + " fields of " + what() + " (" + layout + ")");
  }

  template <class What>
  long long integer(const Token& token, const What& what, long long lo, long long hi) const {
    const auto value = parse_number<long long>(token.text);
    if (value.status == Parse::not_a_number)
      fail(token.line, "expected an integer for " + what() + ", found " + quoted(token.text));
    if (value.status == Parse::out_of_range || value.value < lo || value.value > hi)
      fail(token.line, what() + " " + number_text(token.text) + " is out of range [" +
                           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return value.value;
  }

  template <class What>
  double real(const Token& token, const What& what) const {
    const auto value = parse_number<double>(token.text);
    if (value.status == Parse::not_a_number)
      fail(token.line, "expected a number for " + what() + ", found " + quoted(token.text));
    if (value.status == Parse::out_of_range)
      fail(token.line, what() + " is out of the range of a double (" + quoted(token.text) + ")");
    return value.value;
  }

  // The count that starts a file's header.
  long long header_count(const Token& token, const std::string& expected, const std::string& what) {
    return parse_count(token, tokens_.bytes_left(), source_, expected, what);
  }

  // Nothing may follow the announced entries.
  void expect_end(long long n, const std::string& noun) {
    const Token token = tokens_.next();
    if (token.at_end()) return;
    fail(token.line, "unexpected " + quoted(token.text) + " after the " + std::to_string(n) + " " +
                         noun + " the header announces");
  }

 private:
  Tokenizer tokens_;
  const std::string& source_;
};

class TetgenReader {
 public:
  TetgenReader(std::string_view node_text, std::string_view ele_text, const std::string& node_source,
               const std::string& ele_source, std::vector<std::string>* warnings)
      : node_(node_text, node_source), ele_(ele_text, ele_source), warnings_(warnings) {}

  TetMesh read() {
    read_node_file();
    read_ele_file();
    return build();
  }

 private:
  // ---------------------------------------------------------- .node

  void read_node_file() {
    LineFile& f = node_;
    const Token first = f.tokens().next();
    if (first.at_end()) f.fail(first.line, "expected the number of points, found end of file");
    const long long n = f.header_count(first, "the number of points at the start of the .node file",
                                       "point count");
    if (n == 0) f.fail(first.line, "the header announces no points");
    if (n > kIntMax)
      f.fail(first.line, "point count " + std::to_string(n) + " is more than the " +
                             std::to_string(kIntMax) + " supported");
    long long attributes = 0, markers = 0;
    const auto header = [](const char* what) { return [what] { return std::string(what) + " in the .node header"; }; };
    if (const Token t = f.on_line(first.line); !t.at_end()) {
      const long long dim = f.integer(t, header("the dimension"), std::numeric_limits<long long>::min(),
                                      std::numeric_limits<long long>::max());
      if (dim != 3)
        f.fail(t.line, "dimension " + number_text(t.text) + " in the .node header: only 3-D meshes are read");
    }
    if (const Token t = f.on_line(first.line); !t.at_end())
      attributes = f.header_count(t, "the number of attributes in the .node header", "attribute count");
    if (const Token t = f.on_line(first.line); !t.at_end())
      markers = f.integer(t, header("the number of boundary markers"), 0, 1);
    if (const Token t = f.on_line(first.line); !t.at_end())
      f.fail(t.line, "unexpected " + quoted(t.text) +
                         " after the .node header (points, dimension, attributes, boundary markers)");

    std::string layout = "number, x, y, z";
    if (attributes > 0) layout += ", " + plural(attributes, "attribute", "attributes");
    if (markers > 0) layout += ", boundary marker";
    // A point takes at least 8 bytes: 4 fields, each after a separator.
    const std::size_t capacity = std::min(static_cast<std::size_t>(n), f.tokens().bytes_left() / 8);
    vertices_.reserve(capacity);
    for (long long i = 0; i < n; ++i) {
      const Token number = f.tokens().next();
      if (number.at_end())
        f.fail(number.line, "expected point " + std::to_string(i + 1) + " of " + std::to_string(n) +
                                ", found end of file");
      const long long value = f.integer(number, [&] { return "the number of point " + std::to_string(i + 1); },
                                        std::numeric_limits<long long>::min(),
                                        std::numeric_limits<long long>::max());
      if (i == 0) {
        if (value != 0 && value != 1)
          f.fail(number.line, "the first point is numbered " + number_text(number.text) +
                                  " (TetGen numbers points from 0 or 1)");
        base_ = static_cast<int>(value);
      } else if (value != base_ + i) {
        f.fail(number.line, "point number " + number_text(number.text) + " where " +
                                std::to_string(base_ + i) + " was expected (points are numbered "
                                "consecutively from " + std::to_string(base_) + ")");
      }
      const auto what = [&] { return "point " + std::to_string(value); };
      Vec3 x;
      f.entry(number, 3 + attributes + markers, what, layout, [&](long long k, const Token& token) {
        if (k < 3) {
          const auto coordinate = [&] { return "coordinate " + std::string(kAxis[k]) + " of " + what(); };
          x[k] = f.real(token, coordinate);
          if (!std::isfinite(x[k]))
            f.fail(token.line, coordinate() + " is not a finite number (" + quoted(token.text) + ")");
        } else if (k < 3 + attributes) {
          f.real(token, [&] { return "attribute " + std::to_string(k - 2) + " of " + what(); });
        } else {
          f.integer(token, [&] { return "the boundary marker of " + what(); },
                    std::numeric_limits<int>::min(), kIntMax);
        }
      });
      vertices_.push_back(x);
    }
    f.expect_end(n, "points");
  }

  // ---------------------------------------------------------- .ele

  void read_ele_file() {
    LineFile& f = ele_;
    const Token first = f.tokens().next();
    if (first.at_end()) f.fail(first.line, "expected the number of tetrahedra, found end of file");
    header_line_ = first.line;
    const long long n = f.header_count(first, "the number of tetrahedra at the start of the .ele file",
                                       "tetrahedron count");
    if (n == 0) f.fail(first.line, "the header announces no tetrahedra");
    if (n > kIntMax)
      f.fail(first.line, "tetrahedron count " + std::to_string(n) + " is more than the " +
                             std::to_string(kIntMax) + " supported");
    long long corners = 4, attributes = 0;
    if (const Token t = f.on_line(first.line); !t.at_end()) {
      corners = f.integer(t, [] { return std::string("the nodes per tetrahedron in the .ele header"); },
                          std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max());
      if (corners != 4 && corners != 10)
        f.fail(t.line, "nodes per tetrahedron " + number_text(t.text) +
                           " in the .ele header: expected 4 or 10");
    }
    if (const Token t = f.on_line(first.line); !t.at_end())
      attributes = f.header_count(t, "the number of attributes in the .ele header", "attribute count");
    if (const Token t = f.on_line(first.line); !t.at_end())
      f.fail(t.line, "unexpected " + quoted(t.text) +
                         " after the .ele header (tetrahedra, nodes per tetrahedron, attributes)");

    std::string layout = "number, " + std::to_string(corners) + " point indices";
    if (attributes > 0) layout += ", " + plural(attributes, "attribute", "attributes");
    const long long np = static_cast<long long>(vertices_.size());
    const long long lo = base_, hi = base_ + np - 1;
    const std::size_t capacity = std::min(static_cast<std::size_t>(n), f.tokens().bytes_left() / 10);
    tets_.reserve(capacity);
    tet_numbers_.reserve(capacity);
    tet_lines_.reserve(capacity);
    long long tet_base = 0;
    for (long long i = 0; i < n; ++i) {
      const Token number = f.tokens().next();
      if (number.at_end())
        f.fail(number.line, "expected tetrahedron " + std::to_string(i + 1) + " of " +
                                std::to_string(n) + ", found end of file");
      const long long value = f.integer(number, [&] { return "the number of tetrahedron " + std::to_string(i + 1); },
                                        std::numeric_limits<long long>::min(),
                                        std::numeric_limits<long long>::max());
      if (i == 0) {
        if (value != 0 && value != 1)
          f.fail(number.line, "the first tetrahedron is numbered " + number_text(number.text) +
                                  " (TetGen numbers from 0 or 1)");
        tet_base = value;
      } else if (value != tet_base + i) {
        f.fail(number.line, "tetrahedron number " + number_text(number.text) + " where " +
                                std::to_string(tet_base + i) + " was expected (tetrahedra are "
                                "numbered consecutively from " + std::to_string(tet_base) + ")");
      }
      const auto what = [&] { return "tetrahedron " + std::to_string(value); };
      Tet tet{};
      f.entry(number, corners + attributes, what, layout, [&](long long k, const Token& token) {
        if (k < corners) {
          const auto index = parse_number<long long>(token.text);
          if (index.status == Parse::not_a_number)
            f.fail(token.line, "expected an integer for point index " + std::to_string(k + 1) + " of " +
                                   what() + ", found " + quoted(token.text));
          if (index.status == Parse::out_of_range || index.value < lo || index.value > hi)
            f.fail(token.line, "point index " + number_text(token.text) + " out of range [" +
                                   std::to_string(lo) + ", " + std::to_string(hi) + "] in " + what());
          const int point = static_cast<int>(index.value - base_);
          if (k < 4) {
            tet[k] = point;
          } else {
            if (mid_edge_.empty()) mid_edge_.resize(vertices_.size(), 0);
            mid_edge_[static_cast<std::size_t>(point)] = 1;
          }
        } else {
          f.real(token, [&] { return "attribute " + std::to_string(k - corners + 1) + " of " + what(); });
        }
      });
      tets_.push_back(tet);
      tet_numbers_.push_back(value);
      tet_lines_.push_back(number.line);
    }
    f.expect_end(n, "tetrahedra");
    quadratic_count_ = corners == 10 ? n : 0;
  }

  // ---------------------------------------------------------- the mesh

  TetMesh build() {
    TetMesh mesh;
    mesh.vertices = std::move(vertices_);
    mesh.tets = std::move(tets_);
    const std::size_t count = mesh.vertices.size();
    const std::vector<int> kept = drop_mid_edge_nodes(mesh, mid_edge_);
    if (quadratic_count_ > 0)
      warn(warnings_, ele_.source(), header_line_,
           quadratic_warning(quadratic_count_, "10-node tetrahedron", "10-node tetrahedra",
                             count - kept.size()));
    const Naming naming{[this](int t) { return "tetrahedron " + std::to_string(tet_numbers_[t]); },
                        [this, &kept](int v) { return "point " + std::to_string(base_ + kept[v]); }};
    validate_located(mesh, ele_.source(), tet_lines_, header_line_, naming);
    return mesh;
  }

  LineFile node_;
  LineFile ele_;
  std::vector<std::string>* warnings_;
  int base_ = 0;  // the number of the first point: 0 or 1
  std::vector<Vec3> vertices_;
  std::vector<Tet> tets_;
  std::vector<long long> tet_numbers_;
  std::vector<LineNumber> tet_lines_;
  LineNumber header_line_ = 1;  // of the .ele file
  long long quadratic_count_ = 0;
  std::vector<char> mid_edge_;  // per point: a mid-edge node of a 10-node tet
};

}  // namespace

TetMesh read_tetgen(std::istream& node, std::istream& ele, const std::string& node_source,
                    const std::string& ele_source, std::vector<std::string>* warnings) {
  const std::string node_text = mesh_io_detail::read_all(node, node_source);
  const std::string ele_text = mesh_io_detail::read_all(ele, ele_source);
  return TetgenReader(node_text, ele_text, node_source, ele_source, warnings).read();
}

}  // namespace bbfem
