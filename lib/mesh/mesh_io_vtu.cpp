// The VTK .vtu reader (ASCII UnstructuredGrid, with a small XML scanner of
// its own) and the plain tet mesh .vtu writer (see mesh_io.hpp).
#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/io/atomic_file.hpp>
#include <bbfem/mesh/details/mesh_io_detail.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>
#include <limits>
#include <ostream>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bbfem {
namespace {

using namespace mesh_io_detail;

constexpr long long kIntMax = std::numeric_limits<int>::max();

// ============================================================ XML scanner

struct XmlAttribute {
  std::string_view name;
  std::string value;  // entities decoded
};

struct XmlEvent {
  enum Kind { start_tag, end_tag, characters, end_of_file };
  Kind kind = end_of_file;
  std::string_view name;                 // start and end tags
  std::vector<XmlAttribute> attributes;  // start tags
  bool self_closing = false;             // start tags: <name ... />
  std::string_view text;                 // text: raw, entities not decoded
  LineNumber line = 1;                   // where the event starts

  const std::string* attribute(std::string_view key) const {
    for (const XmlAttribute& a : attributes)
      if (a.name == key) return &a.value;
    return nullptr;
  }
};

bool is_name_start(char c) { return is_alpha(c) || c == '_' || c == ':'; }
bool is_name_char(char c) { return is_name_start(c) || is_digit(c) || c == '-' || c == '.'; }

// Appends code point `cp` as UTF-8.
void append_utf8(std::string& out, unsigned long cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

// Splits an XML document into start tags, end tags and text, skipping
// comments and processing instructions. It checks what it reads (names,
// attribute syntax, entities, closed markup) but not the nesting, which the
// caller tracks. No recursion and no allocation beyond the attribute values.
class XmlScanner {
 public:
  XmlScanner(std::string_view text, const std::string& source) : text_(text), source_(source) {
    if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;  // UTF-8 byte order mark
  }

  XmlEvent next() {
    for (;;) {
      XmlEvent event;
      event.line = line_;
      if (pos_ == text_.size()) return event;
      if (text_[pos_] != '<') {
        const std::size_t start = pos_;
        while (pos_ < text_.size() && text_[pos_] != '<') advance();
        event.kind = XmlEvent::characters;
        event.text = text_.substr(start, pos_ - start);
        return event;
      }
      const std::string_view rest = text_.substr(pos_);
      if (rest.substr(0, 4) == "<!--") {
        skip_past(4, "-->", "comment '<!--'");
        continue;
      }
      if (rest.substr(0, 2) == "<?") {
        skip_past(2, "?>", "processing instruction '<?'");
        continue;
      }
      if (rest.substr(0, 9) == "<![CDATA[")
        fail(line_, "CDATA sections are not supported (a .vtu file has none)");
      if (rest.substr(0, 9) == "<!DOCTYPE")
        fail(line_, "DOCTYPE declarations are not supported (a .vtu file has none)");
      if (rest.substr(0, 2) == "<!") fail(line_, "unexpected markup " + quoted(rest.substr(0, 9)));
      if (rest.substr(0, 2) == "</") {
        advance(2);
        event.kind = XmlEvent::end_tag;
        event.name = name("an element name after '</'");
        skip_spaces();
        expect('>', "'>' to end the end tag '</" + std::string(event.name) + "'", event.line);
        return event;
      }
      advance();
      event.kind = XmlEvent::start_tag;
      event.name = name("an element name after '<'");
      read_attributes(event);
      return event;
    }
  }

 private:
  [[noreturn]] void fail(LineNumber line, const std::string& what) const {
    fail_at(source_, line, what);
  }

  void advance(std::size_t n = 1) {
    for (std::size_t i = 0; i < n && pos_ < text_.size(); ++i)
      if (text_[pos_++] == '\n') ++line_;
  }

  bool skip_spaces() {
    const std::size_t start = pos_;
    while (pos_ < text_.size() && is_space(text_[pos_])) advance();
    return pos_ != start;
  }

  std::string found() const {
    if (pos_ == text_.size()) return "end of file";
    return quoted(text_.substr(pos_, 1));
  }

  void skip_past(std::size_t opening, std::string_view end, const std::string& what) {
    const LineNumber line = line_;
    const std::size_t stop = text_.find(end, pos_ + opening);
    if (stop == std::string_view::npos)
      fail(line, what + " is not closed: expected " + quoted(end) + " before the end of the file");
    advance(stop + end.size() - pos_);
  }

  void expect(char c, const std::string& what, LineNumber start_line) {
    if (pos_ < text_.size() && text_[pos_] == c) return advance();
    if (pos_ == text_.size())
      fail(line_, "expected " + what + ", found end of file (the tag starts on line " +
                      std::to_string(start_line) + ")");
    fail(line_, "expected " + what + ", found " + found());
  }

  std::string_view name(const std::string& what) {
    const std::size_t start = pos_;
    if (pos_ < text_.size() && is_name_start(text_[pos_]))
      while (pos_ < text_.size() && is_name_char(text_[pos_])) advance();
    if (pos_ == start) fail(line_, "expected " + what + ", found " + found());
    return text_.substr(start, pos_ - start);
  }

  void read_attributes(XmlEvent& event) {
    const std::string tag = "<" + std::string(event.name) + ">";
    std::set<std::string_view> keys;  // a set: a tag may hold any number of attributes
    for (;;) {
      const bool spaced = skip_spaces();
      if (pos_ == text_.size())
        fail(line_, "tag " + tag + " (line " + std::to_string(event.line) +
                        ") is not closed: expected '>', found end of file");
      if (text_[pos_] == '>') return advance();
      if (text_[pos_] == '/') {
        advance();
        expect('>', "'>' after '/' in " + tag, event.line);
        event.self_closing = true;
        return;
      }
      if (!spaced) fail(line_, "expected a space, '>' or '/>' in " + tag + ", found " + found());
      const std::string_view key = name("an attribute name, '>' or '/>' in " + tag);
      if (!keys.insert(key).second) fail(line_, "attribute " + quoted(key) + " appears twice in " + tag);
      skip_spaces();
      expect('=', "'=' after attribute " + quoted(key) + " in " + tag, event.line);
      skip_spaces();
      if (pos_ == text_.size() || (text_[pos_] != '"' && text_[pos_] != '\''))
        fail(line_, "expected a quoted value for attribute " + quoted(key) + " in " + tag +
                        ", found " + found());
      const char quote = text_[pos_];
      const LineNumber value_line = line_;
      advance();
      std::string value;
      while (pos_ < text_.size() && text_[pos_] != quote) {
        const char c = text_[pos_];
        if (c == '<')
          fail(line_, "'<' in the value of attribute " + quoted(key) + " in " + tag +
                          " (is its closing quote missing?)");
        if (c == '&') {
          entity(value, key);
          continue;
        }
        value += c;
        advance();
      }
      if (pos_ == text_.size())
        fail(value_line, "the value of attribute " + quoted(key) + " in " + tag +
                             " has no closing quote");
      advance();
      event.attributes.push_back({key, std::move(value)});
    }
  }

  // An entity reference in an attribute value: the five of XML and numeric ones.
  void entity(std::string& out, std::string_view key) {
    // The longest reference is "&#x10FFFF;" (10 bytes): look no further.
    const std::size_t found = text_.substr(pos_, 11).find(';');
    const std::size_t semicolon = found == std::string_view::npos ? found : pos_ + found;
    const bool terminated = semicolon != std::string_view::npos;
    const std::string_view body =
        terminated ? text_.substr(pos_ + 1, semicolon - pos_ - 1) : std::string_view();
    bool ok = terminated;
    if (!ok) {
    } else if (body == "lt") {
      out += '<';
    } else if (body == "gt") {
      out += '>';
    } else if (body == "amp") {
      out += '&';
    } else if (body == "quot") {
      out += '"';
    } else if (body == "apos") {
      out += '\'';
    } else if (body.size() >= 2 && body[0] == '#') {
      const bool hex = body[1] == 'x';
      const std::string_view digits = body.substr(hex ? 2 : 1);
      unsigned long cp = 0;
      const auto [stop, error] =
          std::from_chars(digits.data(), digits.data() + digits.size(), cp, hex ? 16 : 10);
      ok = !digits.empty() && error == std::errc() && stop == digits.data() + digits.size() &&
           cp != 0 && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
      if (ok) append_utf8(out, cp);
    } else {
      ok = false;
    }
    if (!ok) {
      std::size_t end = pos_ + 1;
      while (end < text_.size() && end - pos_ < 12 && (is_alpha(text_[end]) || is_digit(text_[end]) || text_[end] == '#'))
        ++end;
      if (end < text_.size() && text_[end] == ';') ++end;
      fail(line_, "unknown entity " + quoted(text_.substr(pos_, end - pos_)) +
                      " in the value of attribute " + quoted(key) + " (write '&' as '&amp;')");
    }
    advance(semicolon + 1 - pos_);
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  LineNumber line_ = 1;
};

// ============================================================ VTK cell types

struct CellType {
  int type;
  int dim;
  int points;  // -1: any number
  const char* name;
};

constexpr CellType kCellTypes[] = {
    {0, 0, 0, "empty cell"},
    {1, 0, 1, "vertex"},
    {2, 0, -1, "poly-vertex"},
    {3, 1, 2, "line"},
    {4, 1, -1, "poly-line"},
    {5, 2, 3, "triangle"},
    {6, 2, -1, "triangle strip"},
    {7, 2, -1, "polygon"},
    {8, 2, 4, "pixel"},
    {9, 2, 4, "quad"},
    {10, 3, 4, "tetra"},
    {11, 3, 8, "voxel"},
    {12, 3, 8, "hexahedron"},
    {13, 3, 6, "wedge"},
    {14, 3, 5, "pyramid"},
    {15, 3, 10, "pentagonal prism"},
    {16, 3, 12, "hexagonal prism"},
    {21, 1, 3, "quadratic edge"},
    {22, 2, 6, "quadratic triangle"},
    {23, 2, 8, "quadratic quad"},
    {24, 3, 10, "quadratic tetra"},
    {25, 3, 20, "quadratic hexahedron"},
    {26, 3, 15, "quadratic wedge"},
    {27, 3, 13, "quadratic pyramid"},
    {28, 2, 9, "biquadratic quad"},
    {29, 3, 27, "triquadratic hexahedron"},
    {30, 2, 6, "quadratic linear quad"},
    {31, 3, 12, "quadratic linear wedge"},
    {32, 3, 18, "biquadratic quadratic wedge"},
    {33, 3, 24, "biquadratic quadratic hexahedron"},
    {34, 2, 7, "biquadratic triangle"},
    {35, 1, 4, "cubic line"},
    {36, 2, -1, "quadratic polygon"},
    {37, 3, 19, "triquadratic pyramid"},
    {42, 3, -1, "polyhedron"},
    {68, 1, -1, "Lagrange curve"},
    {69, 2, -1, "Lagrange triangle"},
    {70, 2, -1, "Lagrange quadrilateral"},
    {71, 3, -1, "Lagrange tetrahedron"},
    {72, 3, -1, "Lagrange hexahedron"},
    {73, 3, -1, "Lagrange wedge"},
    {74, 3, -1, "Lagrange pyramid"},
    {75, 1, -1, "Bezier curve"},
    {76, 2, -1, "Bezier triangle"},
    {77, 2, -1, "Bezier quadrilateral"},
    {78, 3, -1, "Bezier tetrahedron"},
    {79, 3, -1, "Bezier hexahedron"},
    {80, 3, -1, "Bezier wedge"},
    {81, 3, -1, "Bezier pyramid"},
};

constexpr int kTetra = 10;
constexpr int kQuadraticTetra = 24;

const CellType* find_cell_type(long long type) {
  for (const CellType& t : kCellTypes)
    if (t.type == type) return &t;
  return nullptr;
}

// ============================================================ the reader

struct IntegerRange {
  const char* type;
  long long lo;
  long long hi;
};

constexpr IntegerRange kIntegerTypes[] = {
    {"Int8", -128, 127},
    {"UInt8", 0, 255},
    {"Int16", -32768, 32767},
    {"UInt16", 0, 65535},
    {"Int32", std::numeric_limits<int>::min(), std::numeric_limits<int>::max()},
    {"UInt32", 0, 4294967295LL},
    {"Int64", std::numeric_limits<long long>::min(), std::numeric_limits<long long>::max()},
    // UInt64 values above 2^63 - 1 cannot be an index or a type anyway.
    {"UInt64", 0, std::numeric_limits<long long>::max()},
};

// One DataArray that is read: its attributes and the text directly inside
// it (several pieces when other elements, such as ParaView's
// <InformationKey>, sit between them).
struct DataArray {
  std::string name;  // as in messages: "'connectivity' DataArray"
  std::string type;
  LineNumber line = 0;
  std::vector<std::pair<std::string_view, LineNumber>> text;
};

class VtuReader {
 public:
  VtuReader(std::string_view text, const std::string& source, std::vector<std::string>* warnings)
      : xml_(text, source), source_(source), warnings_(warnings) {}

  TetMesh read() {
    scan();
    return build();
  }

 private:
  enum class Role { skipped, file, grid, piece, points, cells, points_array, connectivity, offsets, types };

  struct Open {
    std::string_view name;
    LineNumber line;
    Role role;
  };

  [[noreturn]] void fail(LineNumber line, const std::string& what) const {
    fail_at(source_, line, what);
  }

  // ---------------------------------------------------------- structure

  void scan() {
    for (;;) {
      XmlEvent event = xml_.next();
      switch (event.kind) {
        case XmlEvent::end_of_file:
          if (!stack_.empty())
            fail(event.line, "unexpected end of file inside <" + std::string(stack_.back().name) +
                                 "> (opened on line " + std::to_string(stack_.back().line) + ")");
          if (!file_line_) fail(event.line, "expected the root element <VTKFile>, found end of file");
          return;
        case XmlEvent::characters:
          on_text(event);
          break;
        case XmlEvent::start_tag:
          if (on_start(event)) return;  // <AppendedData>: the rest is not XML
          break;
        case XmlEvent::end_tag:
          on_end(event);
          break;
      }
    }
  }

  bool is_array(Role role) const {
    return role == Role::points_array || role == Role::connectivity || role == Role::offsets ||
           role == Role::types;
  }

  void on_text(const XmlEvent& event) {
    const bool blank = std::all_of(event.text.begin(), event.text.end(), is_space);
    if (stack_.empty()) {
      if (!blank)
        fail(event.line, "unexpected text " + quoted(first_word(event.text)) +
                             (file_line_ ? " after </VTKFile>" : " before <VTKFile>"));
      return;
    }
    const Role role = stack_.back().role;
    if (is_array(role)) {
      array_of(role).text.emplace_back(event.text, event.line);
    } else if (role != Role::skipped && !blank) {
      fail(event.line, "unexpected text " + quoted(first_word(event.text)) + " inside <" +
                           std::string(stack_.back().name) + ">");
    }
  }

  static std::string_view first_word(std::string_view text) {
    std::size_t b = 0;
    while (b < text.size() && is_space(text[b])) ++b;
    std::size_t e = b;
    while (e < text.size() && !is_space(text[e])) ++e;
    return text.substr(b, e - b);
  }

  // Returns true at <AppendedData>, after which the scan stops.
  bool on_start(const XmlEvent& event) {
    const std::string_view name = event.name;
    Role role = Role::skipped;
    if (stack_.empty()) {
      if (file_line_)
        fail(event.line, "a second root element <" + std::string(name) + "> after </VTKFile>");
      if (name != "VTKFile")
        fail(event.line, "expected the root element <VTKFile>, found <" + std::string(name) + ">");
      file_line_ = event.line;
      const std::string* type = event.attribute("type");
      if (!type) fail(event.line, "<VTKFile> has no type attribute (expected type=\"UnstructuredGrid\")");
      if (*type != "UnstructuredGrid")
        fail(event.line, "VTKFile type " + quoted(*type) +
                             " is not supported (expected \"UnstructuredGrid\", a .vtu file)");
      role = Role::file;
    } else {
      const Role parent = stack_.back().role;
      if (parent == Role::file && name == "AppendedData") {
        if (!grid_line_) fail(event.line, "<AppendedData> before <UnstructuredGrid>");
        return true;
      }
      if (parent == Role::file && name == "UnstructuredGrid") {
        once(grid_line_, event);
        role = Role::grid;
      } else if (parent == Role::grid && name == "Piece") {
        if (piece_line_)
          fail(event.line, "a second <Piece> (the first is on line " + std::to_string(piece_line_) +
                               "): files with several pieces are not supported");
        piece_line_ = event.line;
        num_points_ = piece_count(event, "NumberOfPoints");
        num_cells_ = piece_count(event, "NumberOfCells");
        role = Role::piece;
      } else if (parent == Role::piece && name == "Points") {
        once(points_line_, event);
        role = Role::points;
      } else if (parent == Role::piece && name == "Cells") {
        once(cells_line_, event);
        role = Role::cells;
      } else if (parent == Role::points && name == "DataArray") {
        if (points_.line)
          fail(event.line, "a second <DataArray> in <Points> (the first is on line " +
                               std::to_string(points_.line) + ")");
        start_array(points_, event, "'Points' DataArray");
        role = Role::points_array;
      } else if (parent == Role::cells && name == "DataArray") {
        const std::string* array_name = event.attribute("Name");
        if (array_name && *array_name == "connectivity") role = Role::connectivity;
        else if (array_name && *array_name == "offsets") role = Role::offsets;
        else if (array_name && *array_name == "types") role = Role::types;
        if (role != Role::skipped) {
          DataArray& array = array_of(role);
          if (array.line)
            fail(event.line, "a second '" + *array_name + "' DataArray in <Cells> (the first is on line " +
                                 std::to_string(array.line) + ")");
          start_array(array, event, "'" + *array_name + "' DataArray");
        }
      }
    }
    if (event.self_closing) {
      if (is_array(role)) end_array(role, event.line);
    } else {
      stack_.push_back({name, event.line, role});
    }
    return false;
  }

  void on_end(const XmlEvent& event) {
    if (stack_.empty())
      fail(event.line, "unexpected end tag </" + std::string(event.name) + ">" +
                           (file_line_ ? " after </VTKFile>" : ""));
    const Open& open = stack_.back();
    if (open.name != event.name)
      fail(event.line, "expected </" + std::string(open.name) + "> (opened on line " +
                           std::to_string(open.line) + "), found </" + std::string(event.name) + ">");
    if (is_array(open.role)) end_array(open.role, event.line);
    stack_.pop_back();
  }

  void once(LineNumber& first_line, const XmlEvent& event) {
    if (first_line)
      fail(event.line, "a second <" + std::string(event.name) + "> (the first is on line " +
                           std::to_string(first_line) + ")");
    first_line = event.line;
  }

  long long piece_count(const XmlEvent& event, const char* key) {
    const std::string* value = event.attribute(key);
    if (!value) fail(event.line, std::string("<Piece> has no ") + key + " attribute");
    const auto n = parse_number<long long>(*value);
    if (n.status == Parse::not_a_number)
      fail(event.line, std::string("expected an integer for ") + key + " of <Piece>, found " + quoted(*value));
    if (n.status == Parse::out_of_range || n.value < 0 || n.value > kIntMax)
      fail(event.line, std::string(key) + " " + quoted(*value) + " of <Piece> is out of range [0, " +
                           std::to_string(kIntMax) + "]");
    return n.value;
  }

  DataArray& array_of(Role role) {
    switch (role) {
      case Role::points_array: return points_;
      case Role::connectivity: return connectivity_;
      case Role::offsets: return offsets_;
      default: return types_;
    }
  }

  void start_array(DataArray& array, const XmlEvent& event, const std::string& name) {
    array.name = name;
    array.line = event.line;
    const std::string* format = event.attribute("format");
    if (!format) fail(event.line, "the " + name + " has no format attribute (expected format=\"ascii\")");
    if (*format == "binary")
      fail(event.line, "the " + name +
                           " has format=\"binary\" (base64): only ASCII data is supported (write the "
                           "file with ASCII data, e.g. ParaView's Data Mode: Ascii)");
    if (*format == "appended")
      fail(event.line, "the " + name +
                           " has format=\"appended\": only ASCII data is supported (write the file "
                           "with ASCII data, e.g. ParaView's Data Mode: Ascii)");
    if (*format != "ascii")
      fail(event.line, "the " + name + " has an unknown format " + quoted(*format) + " (expected \"ascii\")");
    const std::string* type = event.attribute("type");
    if (!type) fail(event.line, "the " + name + " has no type attribute");
    array.type = *type;
    if (&array == &points_) {
      if (*type != "Float32" && *type != "Float64")
        fail(event.line, "the " + name + " has type " + quoted(*type) + " (expected Float32 or Float64)");
      const std::string* components = event.attribute("NumberOfComponents");
      if (!components || *components != "3")
        fail(event.line, "the " + name + " has NumberOfComponents=" +
                             (components ? "\"" + shown(*components) + "\"" : std::string("1 (the default)")) +
                             ", expected 3");
    } else if (!integer_range(*type)) {
      fail(event.line, "the " + name + " has type " + quoted(*type) + " (expected an integer type such as Int64)");
    }
  }

  static const IntegerRange* integer_range(const std::string& type) {
    for (const IntegerRange& r : kIntegerTypes)
      if (type == r.type) return &r;
    return nullptr;
  }

  // ---------------------------------------------------------- data

  void end_array(Role role, LineNumber end_line) {
    if (role == Role::points_array) return read_points(end_line);
    DataArray& array = array_of(role);
    std::vector<long long>& values = role == Role::connectivity ? connectivity_values_
                                     : role == Role::offsets    ? offset_values_
                                                                : type_values_;
    std::vector<LineNumber>* lines = role == Role::connectivity ? &connectivity_lines_
                                     : role == Role::offsets    ? &offset_lines_
                                                                : &type_lines_;
    read_integers(array, values, *lines);
    array_end_lines_[static_cast<int>(role)] = end_line;
  }

  void read_points(LineNumber end_line) {
    const bool single = points_.type == "Float32";
    const long long expected = 3 * num_points_;
    std::size_t bytes = 0;
    for (const auto& piece : points_.text) bytes += piece.first.size();
    vertices_.reserve(std::min(static_cast<std::size_t>(num_points_), bytes / 6));
    long long count = 0;
    Vec3 x;
    for (const auto& [text, line] : points_.text) {
      Tokenizer tokens(text, /*hash_comments=*/false, line);
      for (Token token = tokens.next(); !token.at_end(); token = tokens.next()) {
        if (count == expected)
          fail(token.line, "unexpected " + quoted(token.text) + ": the " + points_.name +
                               " holds more than the 3 x " + std::to_string(num_points_) +
                               " numbers of NumberOfPoints=\"" + std::to_string(num_points_) +
                               "\" (line " + std::to_string(piece_line_) + ")");
        const long long point = count / 3;
        const int c = static_cast<int>(count % 3);
        const auto what = [&] { return "coordinate " + std::string(1, "xyz"[c]) + " of point " + std::to_string(point); };
        double value;
        Parse status;
        if (single) {
          const auto v = parse_number<float>(token.text);
          status = v.status;
          value = v.value;
        } else {
          const auto v = parse_number<double>(token.text);
          status = v.status;
          value = v.value;
        }
        if (status == Parse::not_a_number)
          fail(token.line, "expected a number for " + what() + ", found " + quoted(token.text));
        if (status == Parse::out_of_range)
          fail(token.line, what() + " is out of the range of a " + points_.type + " (" +
                               quoted(token.text) + ")");
        if (!std::isfinite(value))
          fail(token.line, what() + " is not a finite number (" + quoted(token.text) + ")");
        x[c] = value;
        if (c == 2) vertices_.push_back(x);
        ++count;
      }
    }
    if (count != expected)
      fail(end_line, "the " + points_.name + " holds " + std::to_string(count) +
                         " numbers, expected 3 x " + std::to_string(num_points_) + " = " +
                         std::to_string(expected) + " for NumberOfPoints=\"" +
                         std::to_string(num_points_) + "\" (line " + std::to_string(piece_line_) + ")");
  }

  void read_integers(const DataArray& array, std::vector<long long>& values, std::vector<LineNumber>& lines) {
    const IntegerRange& range = *integer_range(array.type);
    std::size_t bytes = 0;
    for (const auto& piece : array.text) bytes += piece.first.size();
    values.reserve(bytes / 2);
    lines.reserve(bytes / 2);
    for (const auto& [text, line] : array.text) {
      Tokenizer tokens(text, /*hash_comments=*/false, line);
      for (Token token = tokens.next(); !token.at_end(); token = tokens.next()) {
        const auto v = parse_number<long long>(token.text);
        if (v.status == Parse::not_a_number)
          fail(token.line, "expected an integer in the " + array.name + ", found " + quoted(token.text));
        if (v.status == Parse::out_of_range || v.value < range.lo || v.value > range.hi)
          fail(token.line, "value " + number_text(token.text) + " in the " + array.name +
                               " does not fit its type " + array.type);
        values.push_back(v.value);
        lines.push_back(token.line);
      }
    }
  }

  // ---------------------------------------------------------- the mesh

  TetMesh build() {
    if (!grid_line_) fail(file_line_, "<VTKFile> has no <UnstructuredGrid>");
    if (!piece_line_) fail(grid_line_, "<UnstructuredGrid> has no <Piece>");
    if (!points_line_) fail(piece_line_, "<Piece> has no <Points>");
    if (!points_.line) fail(points_line_, "<Points> has no <DataArray>");
    if (!cells_line_) fail(piece_line_, "<Piece> has no <Cells>");
    for (const DataArray* a : {&connectivity_, &offsets_, &types_})
      if (!a->line)
        fail(cells_line_, std::string("<Cells> has no '") +
                              (a == &connectivity_ ? "connectivity" : a == &offsets_ ? "offsets" : "types") +
                              "' DataArray");
    const auto end_line = [this](Role role) { return array_end_lines_[static_cast<int>(role)]; };
    const auto check_size = [&](const std::vector<long long>& values, const DataArray& array, Role role) {
      if (static_cast<long long>(values.size()) != num_cells_)
        fail(end_line(role), "the " + array.name + " holds " + std::to_string(values.size()) +
                                 " values, expected one per cell: NumberOfCells=\"" +
                                 std::to_string(num_cells_) + "\" (line " + std::to_string(piece_line_) + ")");
    };
    check_size(offset_values_, offsets_, Role::offsets);
    check_size(type_values_, types_, Role::types);
    const long long conn_size = static_cast<long long>(connectivity_values_.size());
    long long begin = 0;
    for (long long c = 0; c < num_cells_; ++c) {
      const long long end = offset_values_[c];
      const LineNumber offset_line = offset_lines_[c];
      if (end < begin)
        fail(offset_line, "offset " + std::to_string(end) + " of cell " + std::to_string(c) +
                              " is less than the one before (" + std::to_string(begin) + ")");
      if (end > conn_size)
        fail(offset_line, "offset " + std::to_string(end) + " of cell " + std::to_string(c) +
                              " is past the end of the " + std::to_string(conn_size) +
                              " values of the 'connectivity' DataArray");
      const long long type_value = type_values_[c];
      const CellType* type = find_cell_type(type_value);
      if (!type)
        fail(type_lines_[c], "cell " + std::to_string(c) + " has an unknown type " + std::to_string(type_value));
      if (type->dim == 3 && type->type != kTetra && type->type != kQuadraticTetra)
        fail(type_lines_[c], "cell " + std::to_string(c) + " has type " + std::to_string(type_value) + " (" +
                                 type->name + "): only tetrahedra (types 10 and 24) are read, mixed "
                                 "meshes are not supported");
      if (type->points >= 0 && end - begin != type->points)
        fail(offset_line, "cell " + std::to_string(c) + " (" + type->name + ") has " +
                              std::to_string(end - begin) + " points, expected " + std::to_string(type->points));
      Tet tet{};
      for (long long k = begin; k < end; ++k) {
        const long long p = connectivity_values_[k];
        if (p < 0 || p >= num_points_)
          fail(connectivity_lines_[k], "cell " + std::to_string(c) + " references point " + std::to_string(p) +
                                           ", out of range [0, " + std::to_string(num_points_) + ")");
        if (k - begin < 4) {
          tet[k - begin] = static_cast<int>(p);
        } else if (type->type == kQuadraticTetra) {
          if (mid_edge_.empty()) mid_edge_.resize(vertices_.size(), 0);
          mid_edge_[static_cast<std::size_t>(p)] = 1;
        }
      }
      if (type->dim == 3) {
        if (type->type == kQuadraticTetra && quadratic_count_++ == 0) quadratic_line_ = type_lines_[c];
        tets_.push_back(tet);
        tet_cells_.push_back(c);
        tet_lines_.push_back(connectivity_lines_[begin]);
      } else if (skipped_count_++ == 0) {
        skipped_line_ = type_lines_[c];
      }
      begin = end;
    }
    if (begin != conn_size)
      fail(end_line(Role::offsets), "the last offset (" + std::to_string(begin) + ") leaves " +
                                        std::to_string(conn_size - begin) +
                                        " values of the 'connectivity' DataArray to no cell");
    if (tets_.empty())
      fail(cells_line_, "no tetrahedra (cell type 10 or 24) among the " + std::to_string(num_cells_) + " cells");
    if (skipped_count_ > 0)
      warn(warnings_, source_, skipped_line_,
           plural(skipped_count_, "cell of dimension 0 to 2 (vertices, lines, faces) was skipped",
                  "cells of dimension 0 to 2 (vertices, lines, faces) were skipped"));

    TetMesh mesh;
    mesh.vertices = std::move(vertices_);
    mesh.tets = std::move(tets_);
    const std::size_t count = mesh.vertices.size();
    const std::vector<int> kept = drop_mid_edge_nodes(mesh, mid_edge_);
    if (quadratic_count_ > 0)
      warn(warnings_, source_, quadratic_line_,
           quadratic_warning(quadratic_count_, "quadratic tetrahedron (cell type 24)",
                             "quadratic tetrahedra (cell type 24)", count - kept.size()));
    const Naming naming{[this](int t) { return "cell " + std::to_string(tet_cells_[t]); },
                        [&kept](int v) { return "point " + std::to_string(kept[v]); }};
    validate_located(mesh, source_, tet_lines_, cells_line_, naming);
    return mesh;
  }

  XmlScanner xml_;
  const std::string& source_;
  std::vector<std::string>* warnings_;
  std::vector<Open> stack_;
  LineNumber file_line_ = 0, grid_line_ = 0, piece_line_ = 0, points_line_ = 0, cells_line_ = 0;
  long long num_points_ = 0, num_cells_ = 0;
  DataArray points_, connectivity_, offsets_, types_;
  LineNumber array_end_lines_[10] = {};
  std::vector<Vec3> vertices_;
  std::vector<long long> connectivity_values_, offset_values_, type_values_;
  std::vector<LineNumber> connectivity_lines_, offset_lines_, type_lines_;
  std::vector<Tet> tets_;
  std::vector<long long> tet_cells_;
  std::vector<LineNumber> tet_lines_;
  long long quadratic_count_ = 0, skipped_count_ = 0;
  LineNumber quadratic_line_ = 0, skipped_line_ = 0;
  std::vector<char> mid_edge_;  // per point: a mid-edge node of a quadratic tet
};

}  // namespace

TetMesh read_vtu_mesh(std::istream& in, const std::string& source, std::vector<std::string>* warnings) {
  const std::string text = mesh_io_detail::read_all(in, source);
  return VtuReader(text, source, warnings).read();
}

void write_vtu_mesh(const TetMesh& mesh, std::ostream& out) {
  using mesh_io_detail::append_number;
  std::string text =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
      "  <UnstructuredGrid>\n"
      "    <Piece NumberOfPoints=\"";
  append_number(text, mesh.num_vertices());
  text += "\" NumberOfCells=\"";
  append_number(text, mesh.num_tets());
  text +=
      "\">\n"
      "      <Points>\n"
      "        <DataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  // Flushed in chunks: one string for a whole large mesh would double its memory.
  const auto flush_if_large = [&] {
    if (text.size() < (1u << 16)) return;
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    text.clear();
  };
  for (const Vec3& x : mesh.vertices) {
    text += "         ";
    for (int c = 0; c < 3; ++c) {
      text += ' ';
      append_number(text, x[c]);
    }
    text += '\n';
    flush_if_large();
  }
  text +=
      "        </DataArray>\n"
      "      </Points>\n"
      "      <Cells>\n"
      "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const Tet& tet : mesh.tets) {
    text += "         ";
    for (const int v : tet) {
      text += ' ';
      append_number(text, v);
    }
    text += '\n';
    flush_if_large();
  }
  text +=
      "        </DataArray>\n"
      "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (int t = 0; t < mesh.num_tets(); ++t) {
    text += t % 10 == 0 ? "          " : " ";
    append_number(text, 4LL * (t + 1));
    if (t % 10 == 9 || t + 1 == mesh.num_tets()) text += '\n';
    flush_if_large();
  }
  text +=
      "        </DataArray>\n"
      "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (int t = 0; t < mesh.num_tets(); ++t) {
    text += t % 20 == 0 ? "          10" : " 10";
    if (t % 20 == 19 || t + 1 == mesh.num_tets()) text += '\n';
    flush_if_large();
  }
  text +=
      "        </DataArray>\n"
      "      </Cells>\n"
      "    </Piece>\n"
      "  </UnstructuredGrid>\n"
      "</VTKFile>\n";
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
}

void write_vtu_mesh(const TetMesh& mesh, const std::string& path) {
  AtomicFile file(path);
  write_vtu_mesh(mesh, file.stream());
  file.commit();
}

}  // namespace bbfem
