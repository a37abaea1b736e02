#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/veg_file.hpp>
#include <bbfem/util/error.hpp>

#include <bbfem/io/atomic_file.hpp>
#include <bbfem/mesh/details/mesh_io_detail.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <istream>
#include <limits>
#include <locale>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace bbfem {

// ============================================================ shared helpers

namespace mesh_io_detail {

bool iequals(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return to_lower(x) == to_lower(y);
         });
}

bool looks_like_keyword(std::string_view token) {
  return !token.empty() && is_alpha(token[0]) &&
         std::all_of(token.begin(), token.end(),
                     [](char c) { return is_alpha(c) || is_digit(c) || c == '_'; });
}

std::string shown(std::string_view token, std::size_t max_chars) {
  std::string out;
  for (const char c : token.substr(0, max_chars)) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\\' || c == '\'') {
      out += '\\';
      out += c;
    } else if (byte >= 0x20 && byte < 0x7f) {
      out += c;
    } else {
      char hex[5];
      std::snprintf(hex, sizeof hex, "\\x%02x", byte);
      out += hex;
    }
  }
  if (token.size() > max_chars) out += "...";
  return out;
}

std::string quoted(std::string_view token) { return "'" + shown(token) + "'"; }

std::string number_text(std::string_view token) { return shown(token, 40); }

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), to_lower);
  return ext;
}

std::string describe(const Token& token) {
  return token.at_end() ? "end of file" : quoted(token.text);
}

Token Tokenizer::next() {
  skip_blanks_and_comments();
  if (pos_ == text_.size()) return {{}, last_line_};
  const std::size_t start = pos_;
  while (pos_ < text_.size() && !is_space(text_[pos_]) && !(hash_comments_ && text_[pos_] == '#'))
    ++pos_;
  last_line_ = line_;
  return {text_.substr(start, pos_ - start), line_};
}

void Tokenizer::skip_blanks_and_comments() {
  while (pos_ < text_.size()) {
    const char c = text_[pos_];
    if (hash_comments_ && c == '#') {
      // Up to the '\n', which the loop then counts.
      while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      continue;
    }
    if (!is_space(c)) return;
    if (c == '\n') ++line_;
    ++pos_;
  }
}

Tokenizer::Quoted Tokenizer::quoted_on_line(std::string_view& out) {
  std::size_t p = pos_;
  while (p < text_.size() && text_[p] != '\n' && is_space(text_[p])) ++p;
  if (p == text_.size() || text_[p] != '"') return Quoted::none;
  const std::size_t open = p++;
  while (p < text_.size() && text_[p] != '"' && text_[p] != '\n') ++p;
  if (p == text_.size() || text_[p] != '"') return Quoted::unterminated;
  out = text_.substr(open + 1, p - open - 1);
  pos_ = p + 1;
  last_line_ = line_;
  return Quoted::ok;
}

void fail_at(const std::string& source, LineNumber line, const std::string& what) {
  throw InputError(source + ":" + std::to_string(line) + ": " + what);
}

void warn(std::vector<std::string>* warnings, const std::string& source, LineNumber line,
          const std::string& what) {
  if (warnings) warnings->push_back(source + ":" + std::to_string(line) + ": warning: " + what);
}

long long parse_count(const Token& token, std::size_t bytes_left, const std::string& source,
                      const std::string& expected, const std::string& what) {
  const auto count = parse_number<long long>(token.text);
  if (token.at_end() || count.status == Parse::not_a_number)
    fail_at(source, token.line, "expected " + expected + ", found " + describe(token));
  const std::string text = number_text(token.text);
  if (token.text[0] == '-' && (count.status == Parse::out_of_range || count.value < 0))
    fail_at(source, token.line, what + " " + text + " is negative");
  if (count.status == Parse::out_of_range || static_cast<unsigned long long>(count.value) > bytes_left)
    fail_at(source, token.line,
            what + " " + text + " is larger than the file can hold (" + std::to_string(bytes_left) +
                " bytes left)");
  return count.value;
}

std::string read_all(std::istream& in, const std::string& source) {
  std::string text;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer), in.gcount() > 0)
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw InputError(source + ": read error");
  return text;
}

namespace {

// Fails at the line of tet t if it repeats a vertex or if validate_mesh
// refuses it on its own (so that its flatness criterion is not copied here).
void check_tet(const TetMesh& mesh, int t, const std::string& source,
               const std::vector<LineNumber>& tet_lines, const Naming& naming) {
  const Tet& v = mesh.tets[t];
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      if (v[a] == v[b]) fail_at(source, tet_lines[t], naming.tet(t) + " repeats " + naming.vertex(v[a]));
  TetMesh alone;
  for (const int i : v) alone.vertices.push_back(mesh.vertices[i]);
  alone.tets.push_back({0, 1, 2, 3});
  try {
    validate_mesh(alone, source);
  } catch (const std::runtime_error&) {
    const double volume = tet_volume(mesh, t);
    std::ostringstream s;
    s.imbue(std::locale::classic());
    // validate_mesh also refuses a positive volume that is tiny for the
    // tet's size; "zero volume" would then read as a wrong claim.
    s << naming.tet(t)
      << (volume < 0 ? " is inverted" : volume == 0 ? " has zero volume" : " is nearly flat")
      << " (signed volume " << std::setprecision(4) << volume << ")";
    fail_at(source, tet_lines[t], s.str());
  }
}

// Fails at the first tet (in file order) with the vertex set of an earlier one.
void check_duplicate_tets(const TetMesh& mesh, const std::string& source,
                          const std::vector<LineNumber>& tet_lines, const Naming& naming) {
  std::vector<std::pair<Tet, int>> keys(mesh.tets.size());
  for (int t = 0; t < mesh.num_tets(); ++t) {
    keys[t] = {mesh.tets[t], t};
    std::sort(keys[t].first.begin(), keys[t].first.end());
  }
  std::sort(keys.begin(), keys.end());  // equal vertex sets together, in file order
  int repeat = -1, original = -1;
  for (std::size_t i = 1, first = 0; i < keys.size(); ++i) {
    if (keys[i].first != keys[i - 1].first) {
      first = i;
    } else if (repeat < 0 || keys[i].second < repeat) {
      repeat = keys[i].second;
      original = keys[first].second;
    }
  }
  if (repeat >= 0)
    fail_at(source, tet_lines[repeat],
            naming.tet(repeat) + " has the same vertices as " + naming.tet(original) + " (line " +
                std::to_string(tet_lines[original]) + ")");
}

}  // namespace

namespace {
/// Off while read_mesh_for_inspection reads: the shape checks of
/// validate_mesh (inverted, flat, duplicate tets) are skipped, the structural
/// ones kept. Thread-local and restored on exit, so other readers are not
/// affected.
thread_local bool t_check_shapes = true;
}  // namespace

void validate_located(const TetMesh& mesh, const std::string& source,
                      const std::vector<LineNumber>& tet_lines, LineNumber fallback_line,
                      const Naming& naming) {
  if (!t_check_shapes) {
    const int nv = mesh.num_vertices();
    if (mesh.tets.empty()) fail_at(source, fallback_line, "mesh has no tetrahedra");
    for (std::size_t t = 0; t < mesh.tets.size(); ++t)
      for (int v : mesh.tets[t])
        if (v < 0 || v >= nv) fail_at(source, fallback_line, naming.tet(static_cast<int>(t)) + " has a vertex out of range");
    for (const Vec3& x : mesh.vertices)
      if (!x.allFinite()) fail_at(source, fallback_line, "a vertex has a non-finite coordinate");
    return;
  }
  try {
    validate_mesh(mesh, source);
  } catch (const std::runtime_error& error) {
    const bool located = tet_lines.size() == mesh.tets.size();
    const int nv = mesh.num_vertices();
    const auto indices_ok = [&](const Tet& tet) {
      return std::all_of(tet.begin(), tet.end(), [&](int v) { return v >= 0 && v < nv; });
    };
    if (located && std::all_of(mesh.tets.begin(), mesh.tets.end(), indices_ok)) {
      for (int t = 0; t < mesh.num_tets(); ++t) check_tet(mesh, t, source, tet_lines, naming);
      check_duplicate_tets(mesh, source, tet_lines, naming);
    }
    // Not found tet by tet: give validate_mesh's own words.
    std::string what = error.what();
    const std::string prefix = source + ": ";
    if (what.compare(0, prefix.size(), prefix) == 0) what.erase(0, prefix.size());
    fail_at(source, fallback_line, what);
  }
}

std::vector<int> drop_mid_edge_nodes(TetMesh& mesh, const std::vector<char>& mid_edge) {
  std::vector<char> drop(mesh.vertices.size(), 0);
  for (std::size_t i = 0; i < mid_edge.size() && i < drop.size(); ++i) drop[i] = mid_edge[i];
  for (const Tet& tet : mesh.tets)
    for (const int v : tet) drop[v] = 0;
  std::vector<int> new_index(mesh.vertices.size(), -1);
  std::vector<int> kept;
  kept.reserve(mesh.vertices.size());
  for (std::size_t i = 0; i < drop.size(); ++i) {
    if (drop[i]) continue;
    new_index[i] = static_cast<int>(kept.size());
    mesh.vertices[kept.size()] = mesh.vertices[i];
    kept.push_back(static_cast<int>(i));
  }
  if (kept.size() == mesh.vertices.size()) return kept;
  mesh.vertices.resize(kept.size());
  mesh.vertices.shrink_to_fit();
  for (Tet& tet : mesh.tets)
    for (int& v : tet) v = new_index[v];
  return kept;
}

std::string quadratic_warning(long long count, const std::string& one, const std::string& many,
                              std::size_t dropped) {
  return (count == 1 ? "1 " + one + " read as its 4 corners"
                     : std::to_string(count) + " " + many + " read as their 4 corners") +
         " (" + plural(static_cast<long long>(dropped), "mid-edge node", "mid-edge nodes") + " dropped)";
}

}  // namespace mesh_io_detail

// ============================================================ medit

namespace {

using namespace mesh_io_detail;

// ------------------------------------------------------------ sections

// Sections a tet mesh does not need. Each is a count and then that many
// entries of `width` numbers (widths from libMeshb's keyword table, element
// sections with their reference). They are skipped, but every token is
// checked to be a number so that a wrong count is still caught.
struct SkippedSection {
  std::string_view keyword;
  int width;
  bool reals;
};

constexpr SkippedSection kSkippedSections[] = {
    {"Edges", 3, false},
    {"Triangles", 4, false},
    {"Quadrilaterals", 5, false},
    {"Prisms", 7, false},
    {"Pentahedra", 7, false},  // medit's older name of Prisms
    {"Pyramids", 6, false},
    {"Hexahedra", 9, false},
    {"Corners", 1, false},
    {"Ridges", 1, false},
    {"RequiredVertices", 1, false},
    {"RequiredEdges", 1, false},
    {"RequiredTriangles", 1, false},
    {"RequiredQuadrilaterals", 1, false},
    {"Normals", 3, true},
    {"Tangents", 3, true},
    {"NormalAtVertices", 2, false},
    {"NormalAtTriangleVertices", 3, false},
    {"NormalAtQuadrilateralVertices", 4, false},
    {"TangentAtVertices", 2, false},
    {"TangentAtEdgeVertices", 3, false},
    {"TangentAtEdges", 3, false},  // medit's older name: edge, vertex of it, tangent
};

const SkippedSection* find_skipped_section(std::string_view keyword) {
  for (const SkippedSection& section : kSkippedSections)
    if (iequals(section.keyword, keyword)) return &section;
  return nullptr;
}

bool is_section_keyword(std::string_view token) {
  for (const std::string_view k : {"MeshVersionFormatted", "Dimension", "Vertices", "Tetrahedra", "End"})
    if (iequals(k, token)) return true;
  return find_skipped_section(token) != nullptr;
}

constexpr int kVertexWidth = 4;  // x y z reference
constexpr int kTetWidth = 5;     // 4 vertex indices and a reference

// How the entries of the section being read are named in messages.
struct EntryKind {
  std::string fields;  // "3 coordinates and a reference"
  std::string noun;    // "vertex"
  long long count;
};

struct Count {
  long long value;
  LineNumber line;
  std::size_t reservable;  // what the bytes left can hold, at most `value`
};

// ------------------------------------------------------------ the reader

class MeditReader {
 public:
  MeditReader(std::string_view text, const std::string& source) : tokens_(text), source_(source) {}

  TetMesh read() {
    read_version();
    Token token = tokens_.next();
    // Whatever follows "End" is not read, as in medit.
    while (!token.at_end() && !iequals(token.text, "End")) {
      read_section(token);
      token = tokens_.next();
    }
    const std::string reached = token.at_end() ? "end of file" : "'End'";
    if (!vertices_line_) fail(token.line, "missing 'Vertices' section (reached " + reached + ")");
    if (!tetrahedra_line_) fail(token.line, "missing 'Tetrahedra' section (reached " + reached + ")");
    validate();
    return std::move(mesh_);
  }

 private:
  [[noreturn]] void fail(LineNumber line, const std::string& what) const {
    fail_at(source_, line, what);
  }

  void read_version() {
    const Token keyword = tokens_.next();
    if (keyword.at_end()) fail(keyword.line, "expected 'MeshVersionFormatted', found end of file");
    if (!iequals(keyword.text, "MeshVersionFormatted")) {
      if (looks_like_keyword(keyword.text))
        fail(keyword.line, "expected 'MeshVersionFormatted' at the start of the file, found " +
                               quoted(keyword.text));
      fail(keyword.line, "unexpected " + quoted(keyword.text) +
                             " at the start of the file (expected 'MeshVersionFormatted': "
                             "is this an ASCII medit file?)");
    }
    // Versions 3 and 4 only widen the integers of the binary format; in
    // ASCII all four read the same.
    const Token value = tokens_.next();
    const auto version = parse_number<long long>(value.text);
    if (value.at_end() || version.status != Parse::ok || version.value < 1 || version.value > 4)
      fail(value.line, "expected a version 1 to 4 after 'MeshVersionFormatted', found " +
                           describe(value));
  }

  void read_section(const Token& keyword) {
    const std::string_view k = keyword.text;
    if (iequals(k, "Dimension")) return read_dimension(keyword);
    if (iequals(k, "Vertices")) return read_vertices(keyword);
    if (iequals(k, "Tetrahedra")) return read_tetrahedra(keyword);
    if (const SkippedSection* section = find_skipped_section(k))
      return skip_section(keyword, *section);
    if (iequals(k, "MeshVersionFormatted"))
      fail(keyword.line, "second 'MeshVersionFormatted' (it belongs once, at the start)");
    if (looks_like_keyword(k)) fail(keyword.line, "unknown keyword " + quoted(k));
    if (parse_number<double>(k).status != Parse::not_a_number)
      fail(keyword.line, "unexpected number " + quoted(k) +
                             " where a section keyword was expected (does the section before "
                             "hold more entries than its count?)");
    fail(keyword.line, "unexpected " + quoted(k) + " where a section keyword was expected");
  }

  // Records the line of a section that may appear once.
  void mark_seen(LineNumber& first_line, const Token& keyword) {
    if (first_line)
      fail(keyword.line, "second " + quoted(keyword.text) + " section (the first is on line " +
                             std::to_string(first_line) + ")");
    first_line = keyword.line;
  }

  void read_dimension(const Token& keyword) {
    mark_seen(dimension_line_, keyword);
    const Token value = tokens_.next();
    const auto dimension = parse_number<long long>(value.text);
    if (value.at_end()) fail(value.line, "expected 'Dimension 3', found 'Dimension' and end of file");
    if (dimension.status != Parse::ok || dimension.value != 3)
      fail(value.line, "expected 'Dimension 3', found '" + shown(keyword.text) + " " +
                           shown(value.text) + "' (only 3D meshes are supported)");
  }

  // The entry count after a section keyword: a non-negative integer. A count
  // above the number of bytes left is impossible even at one byte per entry,
  // so the count itself is reported (corrupt or mistyped); a smaller one that
  // the data does not fill is reported where the entries run out, which
  // tells where the file ends. Either way no more is reserved than the bytes
  // left can hold, so a bad count cannot make the reader allocate absurdly.
  Count read_count(const Token& keyword, const std::string& what, int width) {
    const Token token = tokens_.next();
    const std::size_t bytes_left = tokens_.bytes_left();
    const long long value = parse_count(token, bytes_left, source_,
                                        "a count after " + quoted(keyword.text), what);
    // An entry is `width` tokens of at least one byte, each after a separator.
    const std::size_t capacity = bytes_left / (2 * static_cast<std::size_t>(width));
    return {value, token.line, std::min(static_cast<std::size_t>(value), capacity)};
  }

  // A count of entries that are kept: it must fit the int indices of TetMesh
  // and be positive, since a tet mesh without vertices or tets is no mesh.
  Count read_stored_count(const Token& keyword, const std::string& what, int width) {
    const Count count = read_count(keyword, what, width);
    if (count.value == 0) fail(count.line, quoted(keyword.text) + " section has no entries");
    if (count.value > std::numeric_limits<int>::max())
      fail(count.line, what + " " + std::to_string(count.value) + " is more than the " +
                           std::to_string(std::numeric_limits<int>::max()) + " supported");
    return count;
  }

  // The next token, field `field` (0-based) of entry `i` of a section. At the
  // end of the input or at a section keyword the data is short; the message
  // then says what the whole entry needs, which tells more than one field.
  Token entry_token(const EntryKind& kind, long long i, int field) {
    const Token token = tokens_.next();
    if (token.at_end() || is_section_keyword(token.text)) {
      std::string what = "expected " + kind.fields + " for " + kind.noun + " " + std::to_string(i) +
                         " of " + std::to_string(kind.count) + ", found " + describe(token);
      if (field == 0 && !token.at_end())
        what += " (the section ends after " + std::to_string(i - 1) + ")";
      fail(token.line, what);
    }
    return token;
  }

  void read_vertices(const Token& keyword) {
    if (!dimension_line_)
      fail(keyword.line, "'Vertices' before 'Dimension 3' (the dimension must come first)");
    mark_seen(vertices_line_, keyword);
    const Count count = read_stored_count(keyword, "vertex count", kVertexWidth);
    const int n = static_cast<int>(count.value);
    const EntryKind kind{"3 coordinates and a reference", "vertex", n};
    mesh_.vertices.reserve(count.reservable);
    for (int i = 1; i <= n; ++i) {
      Vec3 x;
      for (int c = 0; c < 3; ++c) x[c] = coordinate(entry_token(kind, i, c), i, c);
      check_reference(entry_token(kind, i, 3), kind, i);
      mesh_.vertices.push_back(x);
    }
  }

  double coordinate(const Token& token, int vertex, int c) const {
    const auto x = parse_number<double>(token.text);
    const std::string name = " of vertex " + std::to_string(vertex);
    if (x.status == Parse::not_a_number)
      fail(token.line, "expected a number for coordinate " + std::to_string(c + 1) + name +
                           ", found " + quoted(token.text));
    if (x.status == Parse::out_of_range)
      fail(token.line, "coordinate " + quoted(token.text) + name + " is out of the range of a double");
    if (!std::isfinite(x.value))
      fail(token.line, "coordinate " + quoted(token.text) + name + " is not a finite number");
    return x.value;
  }

  // References (material or boundary labels) are not kept, but must be ints.
  void check_reference(const Token& token, const EntryKind& kind, long long i) const {
    const auto ref = parse_number<long long>(token.text);
    const std::string name = kind.noun + " " + std::to_string(i);
    if (ref.status == Parse::not_a_number)
      fail(token.line, "expected an integer reference for " + name + ", found " + quoted(token.text));
    if (ref.status == Parse::out_of_range || ref.value < std::numeric_limits<int>::min() ||
        ref.value > std::numeric_limits<int>::max())
      fail(token.line, "reference " + number_text(token.text) + " of " + name + " does not fit in an int");
  }

  void read_tetrahedra(const Token& keyword) {
    // Indices are checked as they are read, which needs the vertex count.
    if (!vertices_line_)
      fail(keyword.line, "'Tetrahedra' before 'Vertices' (the vertices must come first)");
    mark_seen(tetrahedra_line_, keyword);
    const Count count = read_stored_count(keyword, "tetrahedron count", kTetWidth);
    const int n = static_cast<int>(count.value);
    const EntryKind kind{"4 vertex indices and a reference", "tetrahedron", n};
    mesh_.tets.reserve(count.reservable);
    tet_lines_.reserve(count.reservable);
    for (int i = 1; i <= n; ++i) {
      Tet tet;
      LineNumber line = 0;
      for (int c = 0; c < 4; ++c) {
        const Token token = entry_token(kind, i, c);
        if (c == 0) line = token.line;
        tet[c] = vertex_index(token, i, c);
      }
      check_reference(entry_token(kind, i, 4), kind, i);
      mesh_.tets.push_back(tet);
      tet_lines_.push_back(line);
    }
  }

  // The 0-based index of a 1-based vertex index in the file.
  int vertex_index(const Token& token, int tet, int c) const {
    const auto index = parse_number<long long>(token.text);
    if (index.status == Parse::not_a_number)
      fail(token.line, "expected an integer for vertex index " + std::to_string(c + 1) +
                           " of tetrahedron " + std::to_string(tet) + ", found " + quoted(token.text));
    const int nv = mesh_.num_vertices();
    if (index.status == Parse::out_of_range || index.value < 1 || index.value > nv)
      fail(token.line, "vertex index " + number_text(token.text) + " out of range [1, " +
                           std::to_string(nv) + "] in tetrahedron " + std::to_string(tet));
    return static_cast<int>(index.value - 1);
  }

  void skip_section(const Token& keyword, const SkippedSection& section) {
    const std::string name = quoted(section.keyword);
    const Count count = read_count(keyword, name + " count", section.width);
    const std::string one = section.reals ? "a number" : "an integer";
    const std::string fields = section.width == 1 ? one
                               : std::to_string(section.width) + (section.reals ? " numbers" : " integers");
    const EntryKind kind{fields, name + " entry", count.value};
    for (long long i = 1; i <= count.value; ++i) {
      for (int f = 0; f < section.width; ++f) {
        const Token token = entry_token(kind, i, f);
        const Parse status = section.reals ? parse_number<double>(token.text).status
                                           : parse_number<long long>(token.text).status;
        if (status != Parse::ok)
          fail(token.line, "expected " + one + " in " + kind.noun + " " + std::to_string(i) +
                               ", found " + quoted(token.text));
      }
    }
  }

  // validate_mesh decides what a valid mesh is; when it refuses, the message
  // names the first offending tetrahedron at its line.
  void validate() const {
    const Naming naming{[](int t) { return "tetrahedron " + std::to_string(t + 1); },
                        [](int v) { return "vertex " + std::to_string(v + 1); }};
    validate_located(mesh_, source_, tet_lines_, tetrahedra_line_, naming);
  }

  Tokenizer tokens_;
  const std::string& source_;
  TetMesh mesh_;
  std::vector<LineNumber> tet_lines_;  // line of each tet, for validation errors
  // Line of each section that may appear once; 0 until it is seen.
  LineNumber dimension_line_ = 0;
  LineNumber vertices_line_ = 0;
  LineNumber tetrahedra_line_ = 0;
};

// ------------------------------------------------------------ files

constexpr const char* kReadFormats = ".mesh, .msh, .node, .ele, .vtu or .veg";
constexpr const char* kWriteFormats = ".mesh or .vtu";

[[noreturn]] void unsupported_format(const std::string& path, const std::string& ext,
                                     const char* expected) {
  if (ext.empty())
    throw InputError(path + ": unsupported mesh format: no file extension (expected " +
                             expected + ")");
  throw InputError(path + ": unsupported mesh format '" + shown(ext) + "' (expected " +
                           expected + ")");
}

std::ifstream open_for_reading(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(path + ": cannot read: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  return in;
}

// Warnings of a file reader: to the caller's list, or printed to stderr.
class WarningSink {
 public:
  explicit WarningSink(std::vector<std::string>* warnings) : caller_(warnings) {}
  std::vector<std::string>* get() { return caller_ ? caller_ : &own_; }
  void flush() {
    for (const std::string& w : own_) std::cerr << w << '\n';
    own_.clear();
  }

 private:
  std::vector<std::string>* caller_;
  std::vector<std::string> own_;
};

}  // namespace

TetMesh read_medit(std::istream& in, const std::string& source) {
  const std::string text = read_all(in, source);
  return MeditReader(text, source).read();
}

TetMesh read_tetgen(const std::string& path, std::vector<std::string>* warnings) {
  const std::string ext = std::filesystem::path(path).extension().string();
  const std::string lower = lower_extension(path);
  std::string base = path, node_ext = ".node", ele_ext = ".ele";
  if (lower == ".node" || lower == ".ele") {
    base = path.substr(0, path.size() - ext.size());
    if (ext == ".NODE" || ext == ".ELE") node_ext = ".NODE", ele_ext = ".ELE";
  }
  const std::string node_path = base + node_ext, ele_path = base + ele_ext;
  std::ifstream node = open_for_reading(node_path);
  std::ifstream ele = open_for_reading(ele_path);
  WarningSink sink(warnings);
  TetMesh mesh = read_tetgen(node, ele, node_path, ele_path, sink.get());
  sink.flush();
  return mesh;
}

TetMesh read_mesh(const std::string& path, std::vector<std::string>* warnings) {
  const std::string ext = lower_extension(path);
  if (ext == ".node" || ext == ".ele") return read_tetgen(path, warnings);
  if (ext == ".veg") return read_veg(path, warnings).mesh;
  if (ext != ".mesh" && ext != ".msh" && ext != ".vtu") unsupported_format(path, ext, kReadFormats);
  std::ifstream in = open_for_reading(path);
  if (ext == ".mesh") return read_medit(in, path);
  WarningSink sink(warnings);
  TetMesh mesh = ext == ".msh" ? read_gmsh(in, path, sink.get()) : read_vtu_mesh(in, path, sink.get());
  sink.flush();
  return mesh;
}

void write_medit(const TetMesh& mesh, std::ostream& out) {
  std::string text = "MeshVersionFormatted 2\nDimension 3\nVertices\n";
  // Flushed in chunks: one string for a whole large mesh would double its memory.
  const auto flush_if_large = [&] {
    if (text.size() < (1u << 16)) return;
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    text.clear();
  };
  append_number(text, mesh.num_vertices());
  text += '\n';
  for (const Vec3& x : mesh.vertices) {
    for (int c = 0; c < 3; ++c) {
      text += ' ';
      append_number(text, x[c]);
    }
    text += " 0\n";
    flush_if_large();
  }
  text += "Tetrahedra\n";
  append_number(text, mesh.num_tets());
  text += '\n';
  for (const Tet& tet : mesh.tets) {
    for (const int v : tet) {
      text += ' ';
      append_number(text, v + 1);
    }
    text += " 0\n";
    flush_if_large();
  }
  text += "End\n";
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

TetMesh read_mesh_for_inspection(const std::string& path, std::vector<std::string>* warnings) {
  struct Guard {
    Guard() { mesh_io_detail::t_check_shapes = false; }
    ~Guard() { mesh_io_detail::t_check_shapes = true; }
  } guard;
  return read_mesh(path, warnings);
}

void write_mesh(const TetMesh& mesh, const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".vtu") return write_vtu_mesh(mesh, path);
  if (ext != ".mesh") unsupported_format(path, ext, kWriteFormats);
  AtomicFile file(path);
  write_medit(mesh, file.stream());
  file.commit();
}

}  // namespace bbfem
