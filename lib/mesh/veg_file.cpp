// The .veg reader (format in veg_file.hpp). Line oriented, as VegaFEM's own
// parser: each line is cut at '#', split at spaces, tabs and commas, and
// read by the section its last keyword opened. Includes are read where they
// stand, each file with its own line numbers, so a message names the file
// the problem is in.
#include <bbfem/mesh/veg_file.hpp>

#include <bbfem/mesh/details/mesh_io_detail.hpp>
#include <bbfem/util/error.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bbfem {

namespace {

using namespace mesh_io_detail;
namespace fs = std::filesystem;

constexpr int kMaxIncludeDepth = 16;
constexpr const char* kAllElements = "allElements";
constexpr const char* kKeywords = "*VERTICES, *ELEMENTS, *MATERIAL, *SET, *REGION or *INCLUDE";

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

// The fields of a data line: separated by blanks and commas (empty fields
// from ", ," or a trailing comma are dropped, as VegaFEM's sets allow).
std::vector<std::string_view> fields(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (is_space(line[i]) || line[i] == ',')) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_space(line[i]) && line[i] != ',') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

class VegReader {
 public:
  explicit VegReader(std::vector<std::string>* warnings) : warnings_(warnings) {
    file_.sets.push_back({kAllElements, {}});
  }

  void read_text(std::string_view text, const std::string& source, const std::string& dir, int depth) {
    source_ = source;
    dir_ = dir;
    depth_ = depth;
    section_ = Section::none;
    last_line_ = 1;
    LineNumber line = 0;
    std::size_t pos = 0;
    while (pos <= text.size()) {
      const std::size_t end = std::min(text.find('\n', pos), text.size());
      std::string_view content = text.substr(pos, end - pos);
      pos = end + 1;
      ++line;
      line_ = line;
      content = trim(content.substr(0, content.find('#')));
      if (content.empty()) continue;
      last_line_ = line;
      if (content.front() == '*') keyword(content);
      else data(content);
      if (pos > text.size()) break;
    }
    line_ = last_line_;  // a section cut short is reported at its last entry
    end_section();
  }

  VegFile finish(const std::string& main_source) {
    if (!vertices_seen_) fail_at(main_source, 1, "no *VERTICES section");
    if (!elements_seen_) fail_at(main_source, 1, "no *ELEMENTS section");
    for (const Pending& r : pending_regions_) {
      if (!file_.find_set(r.region.set))
        fail_at(r.source, r.line, "region names set " + mesh_io_detail::quoted(r.region.set) + ", which no *SET defines (sets: " +
                                      names(file_.sets) + ")");
      if (!file_.find_material(r.region.material))
        fail_at(r.source, r.line,
                "region names material " + mesh_io_detail::quoted(r.region.material) + ", which no *MATERIAL defines" +
                    (file_.materials.empty() ? std::string(" (there are none)")
                                             : " (materials: " + names(file_.materials) + ")"));
      file_.regions.push_back(r.region);
    }
    // VegaFEM takes |det| for volumes: a negatively oriented tet is as good
    // as a positive one there, so it is turned over here rather than refused.
    int flipped = 0;
    for (Tet& t : file_.mesh.tets)
      if (signed_volume(file_.mesh.vertices[t[0]], file_.mesh.vertices[t[1]], file_.mesh.vertices[t[2]],
                        file_.mesh.vertices[t[3]]) < 0) {
        std::swap(t[2], t[3]);
        ++flipped;
      }
    if (flipped > 0)
      warn(warnings_, elements_source_, elements_line_,
           plural(flipped, "element was", "elements were") +
               " negatively oriented and reoriented (corners 3 and 4 swapped)");
    const Naming naming{[](int t) { return "element " + std::to_string(t + 1); },
                        [](int v) { return "vertex " + std::to_string(v + 1); }};
    validate_located(file_.mesh, elements_source_, tet_lines_, elements_line_, naming);
    return std::move(file_);
  }

 private:
  enum class Section { none, vertices, elements, material, set, region };

  struct Pending {
    VegRegion region;
    std::string source;
    LineNumber line;
  };

  [[noreturn]] void fail(const std::string& what) const { fail_at(source_, line_, what); }

  template <class T>
  static std::string names(const std::vector<T>& items) {
    std::string s;
    for (const T& item : items) s += (s.empty() ? "" : ", ") + item.name;
    return s;
  }

  long long integer(std::string_view token, const std::string& what, long long lo, long long hi) const {
    const auto value = parse_number<long long>(token);
    if (value.status == Parse::not_a_number) fail("expected an integer for " + what + ", found " + mesh_io_detail::quoted(token));
    if (value.status == Parse::out_of_range || value.value < lo || value.value > hi)
      fail(what + " " + number_text(token) + " is out of range [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]");
    return value.value;
  }

  // A 1-based entry number in [1, n], returned 0-based; messages read
  // "<names> 9, out of range [1, 5]".
  int index(std::string_view token, const std::string& names, int n) const {
    const auto value = parse_number<long long>(token);
    if (value.status == Parse::not_a_number) fail(names + " " + mesh_io_detail::quoted(token) + ", not an integer");
    if (value.status == Parse::out_of_range || value.value < 1 || value.value > n)
      fail(names + " " + number_text(token) + ", out of range [1, " + std::to_string(n) + "]");
    return static_cast<int>(value.value - 1);
  }

  double real(std::string_view token, const std::string& what) const {
    const auto value = parse_number<double>(token);
    if (value.status != Parse::ok || !std::isfinite(value.value))
      fail("expected a finite number for " + what + ", found " + mesh_io_detail::quoted(token));
    return value.value;
  }

  // A count line: the count, then up to 3 further integers, of which the
  // first must be `expected_second` (the dimension, or the vertices per
  // element) and the others are ignored (TetGen's attribute and marker counts).
  long long count_line(const std::vector<std::string_view>& f, const std::string& what, long long expected_second,
                       const std::string& second_name) const {
    if (f.size() > 4) fail("unexpected " + mesh_io_detail::quoted(f[4]) + " after the count line of " + what);
    const long long n = integer(f[0], "the number of " + what, 1, std::numeric_limits<int>::max());
    if (f.size() > 1) {
      const long long second = integer(f[1], second_name, 0, std::numeric_limits<int>::max());
      if (second != expected_second)
        fail(second_name + " is " + std::to_string(second) + ", expected " + std::to_string(expected_second) +
             (expected_second == 4 ? " (only tetrahedral meshes are read)" : ""));
    }
    for (std::size_t k = 2; k < f.size(); ++k) integer(f[k], "the count line's field " + std::to_string(k + 1), 0,
                                                       std::numeric_limits<int>::max());
    return n;
  }

  void keyword(std::string_view content) {
    end_section();
    std::size_t cut = 0;
    while (cut < content.size() && !is_space(content[cut]) && content[cut] != ',') ++cut;
    const std::string word = upper(content.substr(0, cut));
    const std::string arg(trim(content.substr(cut)));
    header_line_ = line_;
    const auto need_name = [&](const char* what) {
      if (arg.empty()) fail(word + " needs a " + what);
    };
    if (!arg.empty() && (word == "*VERTICES" || word == "*ELEMENTS" || word == "*REGION"))
      fail("unexpected " + mesh_io_detail::quoted(arg) + " after " + word + " (its entries go on the next lines)");
    if (word == "*VERTICES") {
      if (vertices_seen_) fail("a second *VERTICES section (the first is at " + vertices_where_ + ")");
      vertices_seen_ = true;
      vertices_where_ = source_ + ":" + std::to_string(line_);
      section_ = Section::vertices;
      count_ = -1;
    } else if (word == "*ELEMENTS") {
      if (elements_seen_) fail("a second *ELEMENTS section (the first is at " + elements_source_ + ":" +
                               std::to_string(elements_line_) + ")");
      if (!vertices_seen_) fail("*ELEMENTS before *VERTICES");
      elements_seen_ = true;
      elements_source_ = source_;
      elements_line_ = line_;
      section_ = Section::elements;
      element_type_read_ = false;
      count_ = -1;
    } else if (word == "*MATERIAL") {
      need_name("material name");
      if (file_.find_material(arg)) fail("a second material named " + mesh_io_detail::quoted(arg));
      file_.materials.push_back({arg, 0, 0, 0});
      section_ = Section::material;
      material_read_ = false;
    } else if (word == "*SET") {
      need_name("set name");
      if (!elements_seen_) fail("*SET before *ELEMENTS (element numbers are checked against the element count)");
      if (arg == kAllElements && !all_elements_replaced_) {
        file_.sets.erase(file_.sets.begin());  // an explicit allElements replaces the predefined one
        all_elements_replaced_ = true;
      } else if (file_.find_set(arg)) {
        fail("a second set named " + mesh_io_detail::quoted(arg));
      }
      file_.sets.push_back({arg, {}});
      section_ = Section::set;
    } else if (word == "*REGION") {
      section_ = Section::region;
      region_lines_ = 0;
    } else if (word == "*INCLUDE") {
      need_name("file path");
      include(arg);
      section_ = Section::none;
    } else {
      fail("unknown section " + mesh_io_detail::quoted(content.substr(0, cut)) + " (expected " + kKeywords + ")");
    }
  }

  void include(const std::string& arg) {
    if (depth_ >= kMaxIncludeDepth)
      fail("*INCLUDE nested more than " + std::to_string(kMaxIncludeDepth) + " deep (does a file include itself?)");
    fs::path p(arg);
    if (p.is_relative() && !dir_.empty()) p = fs::path(dir_) / p;
    const std::string path = p.lexically_normal().string();
    std::error_code ec;
    std::ifstream in;
    if (fs::is_directory(path, ec)) fail("included file " + mesh_io_detail::quoted(path) + " is a directory");
    in.open(path, std::ios::binary);
    if (!in) fail("cannot open included file " + mesh_io_detail::quoted(path) + ": " + std::strerror(errno));
    const std::string text = read_all(in, path);
    // The includer's position is restored after the included file.
    const std::string source = source_, dir = dir_;
    const LineNumber line = line_;
    const int depth = depth_;
    read_text(text, path, p.parent_path().string(), depth + 1);
    source_ = source;
    dir_ = dir;
    line_ = last_line_ = line;
    depth_ = depth;
  }

  // Checks that the section that ends at line_ is complete.
  void end_section() {
    const std::string at = " (section at line " + std::to_string(header_line_) + ")";
    switch (section_) {
      case Section::vertices:
        if (count_ < 0) fail("*VERTICES has no count line" + at);
        if (read_ < count_)
          fail("*VERTICES lists " + std::to_string(read_) + " of its " + plural(count_, "vertex", "vertices") + at);
        break;
      case Section::elements:
        if (!element_type_read_) fail("*ELEMENTS has no element type line (expected TET)" + at);
        if (count_ < 0) fail("*ELEMENTS has no count line" + at);
        if (read_ < count_)
          fail("*ELEMENTS lists " + std::to_string(read_) + " of its " + plural(count_, "element", "elements") + at);
        break;
      case Section::material:
        if (!material_read_) fail("*MATERIAL " + file_.materials.back().name + " has no parameter line" + at);
        break;
      case Section::set: {
        std::vector<int>& e = file_.sets.back().elements;
        std::sort(e.begin(), e.end());
        e.erase(std::unique(e.begin(), e.end()), e.end());
        break;
      }
      case Section::region:
        if (region_lines_ == 0) fail("*REGION has no '<set>, <material>' line" + at);
        break;
      case Section::none: break;
    }
    section_ = Section::none;
  }

  void data(std::string_view content) {
    const std::vector<std::string_view> f = fields(content);
    if (f.empty()) return;  // separators only (",", ", ,"): no entry, like a blank line
    switch (section_) {
      case Section::none:
        fail("data outside a section: " + mesh_io_detail::quoted(f[0]) + " (expected a keyword line: " + kKeywords + ")");
      case Section::vertices: return vertex_line(f);
      case Section::elements: return element_line(f);
      case Section::material: return material_line(f);
      case Section::set: return set_line(f);
      case Section::region: return region_line(f);
    }
  }

  void vertex_line(const std::vector<std::string_view>& f) {
    if (count_ < 0) {
      count_ = count_line(f, "vertices", 3, "the dimension");
      read_ = 0;
      file_.mesh.vertices.reserve(static_cast<std::size_t>(std::min<long long>(count_, 1 << 20)));
      return;
    }
    if (read_ == count_) fail("more vertices than the count " + std::to_string(count_));
    if (f.size() != 4) fail("vertex line has " + plural(static_cast<long long>(f.size()), "field", "fields") +
                            ", expected 4 (number x y z)");
    const long long number = integer(f[0], "the vertex number", 0, std::numeric_limits<int>::max());
    if (number != read_ + 1)
      fail("vertex number " + std::to_string(number) + " out of sequence, expected " + std::to_string(read_ + 1) +
           " (.veg numbers vertices from 1)");
    Vec3 x;
    for (int c = 0; c < 3; ++c) x[c] = real(f[c + 1], std::string("coordinate ") + "xyz"[c] + " of vertex " +
                                                     std::to_string(number));
    file_.mesh.vertices.push_back(x);
    ++read_;
  }

  void element_line(const std::vector<std::string_view>& f) {
    if (!element_type_read_) {
      const std::string type = upper(f[0]);
      if (is_digit(f[0][0])) fail("*ELEMENTS needs its element type line (TET) before the count line");
      if (type != "TET" || f.size() != 1)
        fail("element type " + mesh_io_detail::quoted(content_of(f)) + " is not supported (only TET: tetrahedral meshes)");
      element_type_read_ = true;
      return;
    }
    if (count_ < 0) {
      count_ = count_line(f, "elements", 4, "the number of vertices per element");
      read_ = 0;
      file_.mesh.tets.reserve(static_cast<std::size_t>(std::min<long long>(count_, 1 << 20)));
      return;
    }
    if (read_ == count_) fail("more elements than the count " + std::to_string(count_));
    if (f.size() != 5) fail("element line has " + plural(static_cast<long long>(f.size()), "field", "fields") +
                            ", expected 5 (number v1 v2 v3 v4)");
    const long long number = integer(f[0], "the element number", 0, std::numeric_limits<int>::max());
    if (number != read_ + 1)
      fail("element number " + std::to_string(number) + " out of sequence, expected " + std::to_string(read_ + 1) +
           " (.veg numbers elements from 1)");
    Tet t;
    for (int k = 0; k < 4; ++k)
      t[k] = index(f[k + 1], "element " + std::to_string(number) + " names vertex", file_.mesh.num_vertices());
    file_.mesh.tets.push_back(t);
    tet_lines_.push_back(line_);
    // No *SET can precede the elements: the only set yet is allElements.
    file_.sets.front().elements.push_back(static_cast<int>(read_));
    ++read_;
  }

  static std::string content_of(const std::vector<std::string_view>& f) {
    std::string s;
    for (std::string_view x : f) s += (s.empty() ? "" : " ") + std::string(x);
    return s;
  }

  void material_line(const std::vector<std::string_view>& f) {
    VegMaterial& m = file_.materials.back();
    if (material_read_) fail("*MATERIAL " + m.name + " takes one parameter line (ENU, density, E, nu)");
    if (upper(f[0]) != "ENU")
      fail("material type " + mesh_io_detail::quoted(f[0]) + " is not supported (expected ENU, density, E, nu)");
    if (f.size() != 4)
      fail("ENU material line has " + plural(static_cast<long long>(f.size()), "field", "fields") +
           ", expected 4 (ENU, density, E, nu)");
    m.density = real(f[1], "the density");
    m.young = real(f[2], "Young's modulus E");
    m.poisson = real(f[3], "the Poisson ratio nu");
    if (!(m.density > 0)) fail("the density of material " + m.name + " must be > 0, got " + number_text(f[1]));
    if (!(m.young > 0)) fail("Young's modulus of material " + m.name + " must be > 0, got " + number_text(f[2]));
    if (!(m.poisson > -1 && m.poisson < 0.5))
      fail("the Poisson ratio of material " + m.name + " must be in (-1, 0.5), got " + number_text(f[3]));
    material_read_ = true;
  }

  void set_line(const std::vector<std::string_view>& f) {
    VegElementSet& s = file_.sets.back();
    const int ne = file_.mesh.num_tets();
    for (std::string_view token : f) s.elements.push_back(index(token, "set " + s.name + " names element", ne));
  }

  void region_line(const std::vector<std::string_view>& f) {
    if (f.size() != 2)
      fail("region line has " + plural(static_cast<long long>(f.size()), "field", "fields") +
           ", expected 2 (<set>, <material>)");
    pending_regions_.push_back({{std::string(f[0]), std::string(f[1])}, source_, line_});
    ++region_lines_;
  }

  std::vector<std::string>* warnings_;
  VegFile file_;
  // Where the reading is.
  std::string source_, dir_;
  LineNumber line_ = 1;
  LineNumber last_line_ = 1;  // of the last non-blank line
  LineNumber header_line_ = 1;
  int depth_ = 0;
  Section section_ = Section::none;
  // Section state.
  long long count_ = -1, read_ = 0;
  bool element_type_read_ = false;
  bool material_read_ = false;
  int region_lines_ = 0;
  // Whole-file state.
  bool vertices_seen_ = false, elements_seen_ = false, all_elements_replaced_ = false;
  std::string vertices_where_;
  std::string elements_source_;
  LineNumber elements_line_ = 1;
  std::vector<LineNumber> tet_lines_;
  std::vector<Pending> pending_regions_;
};

}  // namespace

const VegElementSet* VegFile::find_set(const std::string& name) const {
  for (const VegElementSet& s : sets)
    if (s.name == name) return &s;
  return nullptr;
}

const VegMaterial* VegFile::find_material(const std::string& name) const {
  for (const VegMaterial& m : materials)
    if (m.name == name) return &m;
  return nullptr;
}

VegFile read_veg(std::istream& in, const std::string& source, const std::string& include_dir,
                 std::vector<std::string>* warnings) {
  const std::string text = read_all(in, source);
  VegReader reader(warnings);
  reader.read_text(text, source, include_dir, 0);
  return reader.finish(source);
}

VegFile read_veg(const std::string& path, std::vector<std::string>* warnings) {
  std::error_code ec;
  std::ifstream in;
  if (!fs::is_directory(path, ec)) in.open(path, std::ios::binary);
  if (fs::is_directory(path, ec)) throw InputError(path + ": cannot read: is a directory");
  if (!in) throw InputError(path + ": cannot open: " + std::strerror(errno));
  std::vector<std::string> own;
  VegFile file = read_veg(in, path, fs::path(path).parent_path().string(), warnings ? warnings : &own);
  for (const std::string& w : own) std::cerr << w << '\n';
  return file;
}

}  // namespace bbfem
