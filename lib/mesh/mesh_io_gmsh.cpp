// The Gmsh .msh reader: ASCII formats 2.2 and 4.1 (see mesh_io.hpp).
#include <bbfem/mesh/mesh_io.hpp>
#include <bbfem/mesh/details/mesh_io_detail.hpp>

#include <algorithm>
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

// Gmsh's element types (the "MSH file format" chapter of its manual): how
// many nodes each has, which a reader must know to skip one.
struct ElementType {
  int type;
  int nodes;
  int dim;
  const char* name;
};

constexpr ElementType kElementTypes[] = {
    {1, 2, 1, "2-node line"},          {2, 3, 2, "3-node triangle"},
    {3, 4, 2, "4-node quadrangle"},    {4, 4, 3, "4-node tetrahedron"},
    {5, 8, 3, "8-node hexahedron"},    {6, 6, 3, "6-node prism"},
    {7, 5, 3, "5-node pyramid"},       {8, 3, 1, "3-node line"},
    {9, 6, 2, "6-node triangle"},      {10, 9, 2, "9-node quadrangle"},
    {11, 10, 3, "10-node tetrahedron"}, {12, 27, 3, "27-node hexahedron"},
    {13, 18, 3, "18-node prism"},      {14, 14, 3, "14-node pyramid"},
    {15, 1, 0, "1-node point"},        {16, 8, 2, "8-node quadrangle"},
    {17, 20, 3, "20-node hexahedron"}, {18, 15, 3, "15-node prism"},
    {19, 13, 3, "13-node pyramid"},    {20, 9, 2, "9-node triangle"},
    {21, 10, 2, "10-node triangle"},   {22, 12, 2, "12-node triangle"},
    {23, 15, 2, "15-node triangle"},   {24, 15, 2, "15-node triangle"},
    {25, 21, 2, "21-node triangle"},   {26, 4, 1, "4-node line"},
    {27, 5, 1, "5-node line"},         {28, 6, 1, "6-node line"},
    {29, 20, 3, "20-node tetrahedron"}, {30, 35, 3, "35-node tetrahedron"},
    {31, 56, 3, "56-node tetrahedron"}, {92, 64, 3, "64-node hexahedron"},
    {93, 125, 3, "125-node hexahedron"},
};

constexpr int kTet4 = 4;
constexpr int kTet10 = 11;

const ElementType* find_element_type(long long type) {
  for (const ElementType& t : kElementTypes)
    if (t.type == type) return &t;
  return nullptr;
}

const char* const kAxis[] = {"x", "y", "z"};

class GmshReader {
 public:
  GmshReader(std::string_view text, const std::string& source, std::vector<std::string>* warnings)
      : tokens_(text, /*hash_comments=*/false), source_(source), warnings_(warnings) {}

  TetMesh read() {
    const Token first = tokens_.next();
    if (first.at_end()) fail(first.line, "expected '$MeshFormat', found end of file");
    if (first.text != "$MeshFormat") {
      if (first.text == "$NOD" || first.text == "$NOE")
        fail(first.line, "found " + quoted(first.text) +
                             ": this is a version 1 .msh file (only versions 2.2 and 4.1 are read)");
      fail(first.line, "expected '$MeshFormat' at the start of the file, found " + quoted(first.text) +
                           (first.text[0] == '$' ? "" : " (is this a Gmsh .msh file?)"));
    }
    read_format();
    Token token = tokens_.next();
    for (; !token.at_end(); token = tokens_.next()) read_section(token);
    if (!nodes_line_) fail(token.line, "missing '$Nodes' section (reached end of file)");
    if (!elements_line_) fail(token.line, "missing '$Elements' section (reached end of file)");
    return build();
  }

 private:
  [[noreturn]] void fail(LineNumber line, const std::string& what) const {
    fail_at(source_, line, what);
  }

  // ---------------------------------------------------------- tokens

  // The next token of a section's data: the end of the file or a '$' (the
  // next section's marker: no number starts with it) means the data is short.
  template <class What>
  Token data(const What& expected) {
    const Token token = tokens_.next();
    if (token.at_end() || token.text[0] == '$')
      fail(token.line, "expected " + expected() + ", found " + describe(token));
    return token;
  }

  template <class What>
  long long integer(const Token& token, const What& what, long long lo, long long hi) {
    const auto value = parse_number<long long>(token.text);
    if (value.status == Parse::not_a_number)
      fail(token.line, "expected an integer for " + what() + ", found " + quoted(token.text));
    if (value.status == Parse::out_of_range || value.value < lo || value.value > hi)
      fail(token.line, what() + " " + number_text(token.text) + " is out of range [" +
                           std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return value.value;
  }

  template <class What>
  long long next_integer(const What& what, long long lo, long long hi) {
    return integer(data([&] { return "an integer for " + what(); }), what, lo, hi);
  }

  template <class What>
  double next_real(const What& what) {
    const Token token = data([&] { return "a number for " + what(); });
    const auto value = parse_number<double>(token.text);
    if (value.status == Parse::not_a_number)
      fail(token.line, "expected a number for " + what() + ", found " + quoted(token.text));
    if (value.status == Parse::out_of_range)
      fail(token.line, what() + " is out of the range of a double (" + quoted(token.text) + ")");
    return value.value;
  }

  // A count after a section keyword or in a block header.
  long long next_count(const std::string& expected, const std::string& what) {
    const Token token = tokens_.next();
    if (!token.at_end() && token.text[0] == '$')
      fail(token.line, "expected " + expected + ", found " + quoted(token.text));
    return parse_count(token, tokens_.bytes_left(), source_, expected, what);
  }

  void expect_end(std::string_view name, const std::string& after) {
    const Token token = tokens_.next();
    if (token.text.size() == name.size() + 4 && token.text.substr(0, 4) == "$End" &&
        token.text.substr(4) == name)
      return;
    std::string what = "expected '$End" + std::string(name) + "' after " + after + ", found " +
                       describe(token);
    if (!token.at_end() && parse_number<double>(token.text).status != Parse::not_a_number)
      what += " (is the count too small?)";
    fail(token.line, what);
  }

  // ---------------------------------------------------------- sections

  void read_format() {
    const Token version = tokens_.next();
    const auto number = parse_number<double>(version.text);
    if (version.at_end() || number.status != Parse::ok)
      fail(version.line, "expected a version number after '$MeshFormat', found " + describe(version));
    const std::string_view v = version.text;
    if (v == "4.1") {
      version_ = 4;
    } else if (v == "2" || v == "2.0" || v == "2.1" || v == "2.2") {
      version_ = 2;
    } else {
      fail(version.line, "unsupported .msh version " + quoted(v) +
                             " (only versions 2.2 and 4.1 are read)");
    }
    const Token type = tokens_.next();
    const auto file_type = parse_number<long long>(type.text);
    if (type.at_end() || file_type.status != Parse::ok || (file_type.value != 0 && file_type.value != 1))
      fail(type.line, "expected the file type 0 (ASCII) after the version, found " + describe(type));
    if (file_type.value == 1)
      fail(type.line,
           "binary .msh files are not supported (file-type 1 in $MeshFormat): save the mesh as "
           "ASCII (gmsh option Mesh.Binary = 0)");
    const Token size = tokens_.next();
    const auto data_size = parse_number<long long>(size.text);
    if (size.at_end() || data_size.status != Parse::ok || data_size.value < 1 || data_size.value > 16)
      fail(size.line, "expected the data size (8) after the file type, found " + describe(size));
    expect_end("MeshFormat", "the version, file type and data size");
  }

  void read_section(const Token& keyword) {
    const std::string_view k = keyword.text;
    if (k[0] != '$' || !looks_like_keyword(k.substr(1))) {
      std::string what = "unexpected " + quoted(k) + " where a section such as '$Nodes' was expected";
      if (parse_number<double>(k).status != Parse::not_a_number)
        what = "unexpected number " + quoted(k) +
               " where a section such as '$Nodes' was expected (does the section before hold "
               "more entries than its count?)";
      fail(keyword.line, what);
    }
    const std::string_view name = k.substr(1);
    if (name.substr(0, 3) == "End") fail(keyword.line, quoted(k) + " without a section to end");
    if (name == "MeshFormat") fail(keyword.line, "second '$MeshFormat' (it belongs once, at the start)");
    if (name == "Nodes") {
      mark_seen(nodes_line_, keyword);
      return version_ == 4 ? read_nodes_41(keyword) : read_nodes_22(keyword);
    }
    if (name == "Elements") {
      if (!nodes_line_)
        fail(keyword.line, "'$Elements' before '$Nodes' (the nodes must come first)");
      mark_seen(elements_line_, keyword);
      return version_ == 4 ? read_elements_41(keyword) : read_elements_22(keyword);
    }
    if (name == "PhysicalNames") {
      mark_seen(physical_names_line_, keyword);
      return read_physical_names();
    }
    if (name == "Entities" && version_ == 4) {
      mark_seen(entities_line_, keyword);
      return read_entities();
    }
    skip_section(keyword);
  }

  void mark_seen(LineNumber& first_line, const Token& keyword) {
    if (first_line)
      fail(keyword.line, "second " + quoted(keyword.text) + " section (the first is on line " +
                             std::to_string(first_line) + ")");
    first_line = keyword.line;
  }

  // Sections a tet mesh does not need ($Periodic, $NodeData, $Comments, and
  // any a newer gmsh writes) are skipped as gmsh skips them: up to their
  // "$End..." token, which must be there.
  void skip_section(const Token& keyword) {
    const std::string end = "$End" + std::string(keyword.text.substr(1));
    Token token = tokens_.next();
    while (!token.at_end() && token.text != end) token = tokens_.next();
    if (token.at_end())
      fail(token.line, "section " + quoted(keyword.text) + " (line " + std::to_string(keyword.line) +
                           ") is not closed: expected " + quoted(end) + ", found end of file");
  }

  void read_physical_names() {
    const long long n = next_count("the number of physical names after '$PhysicalNames'",
                                   "physical name count");
    for (long long i = 1; i <= n; ++i) {
      const auto entry = [&] { return "physical name " + std::to_string(i) + " of " + std::to_string(n); };
      next_integer([&] { return "the dimension of " + entry(); }, 0, 3);
      const long long tag =
          next_integer([&] { return "the tag of " + entry(); }, std::numeric_limits<int>::min(), kIntMax);
      std::string_view name;
      switch (tokens_.quoted_on_line(name)) {
        case Tokenizer::Quoted::ok:
          break;
        case Tokenizer::Quoted::unterminated:
          fail(tokens_.last_line(), "the name of physical group " + std::to_string(tag) +
                                        " has no closing '\"' on its line");
        case Tokenizer::Quoted::none:
          fail(tokens_.last_line(), "expected a quoted name after physical tag " + std::to_string(tag) +
                                        ", found " + describe(tokens_.peek()));
      }
    }
    expect_end("PhysicalNames", std::to_string(n) + " physical names");
  }

  // 4.1: points, curves, surfaces and volumes with their bounding boxes,
  // physical tags and bounding entities. Checked, not kept.
  void read_entities() {
    static const char* const kNames[] = {"point", "curve", "surface", "volume"};
    long long counts[4];
    for (int d = 0; d < 4; ++d)
      counts[d] = next_count("the number of " + std::string(kNames[d]) + " entities in '$Entities'",
                             std::string(kNames[d]) + " entity count");
    for (int d = 0; d < 4; ++d) {
      for (long long i = 1; i <= counts[d]; ++i) {
        const auto entry = [&] { return std::string(kNames[d]) + " entity " + std::to_string(i); };
        next_integer([&] { return "the tag of " + entry(); }, std::numeric_limits<int>::min(), kIntMax);
        for (int c = 0; c < (d == 0 ? 3 : 6); ++c)
          next_real([&] { return (d == 0 ? "a coordinate of " : "the bounding box of ") + entry(); });
        const long long physicals =
            next_count("the number of physical tags of " + entry(), "physical tag count");
        for (long long p = 0; p < physicals; ++p)
          next_integer([&] { return "a physical tag of " + entry(); }, std::numeric_limits<int>::min(),
                       kIntMax);
        if (d == 0) continue;
        const long long bounding =
            next_count("the number of bounding entities of " + entry(), "bounding entity count");
        for (long long b = 0; b < bounding; ++b)
          next_integer([&] { return "a bounding entity of " + entry(); },
                       std::numeric_limits<int>::min(), kIntMax);
      }
    }
    expect_end("Entities", "the entities");
  }

  // ---------------------------------------------------------- nodes

  long long node_count(const std::string& expected) {
    const Token token = tokens_.peek();
    const long long n = next_count(expected, "node count");
    if (n == 0) fail(token.line, "'$Nodes' section has no nodes");
    if (n > kIntMax)
      fail(token.line, "node count " + std::to_string(n) + " is more than the " +
                           std::to_string(kIntMax) + " supported");
    // A node takes at least 8 bytes: a tag and 3 coordinates, each after a separator.
    const std::size_t capacity = tokens_.bytes_left() / 8;
    coords_.reserve(std::min(static_cast<std::size_t>(n), capacity));
    node_tags_.reserve(coords_.capacity());
    node_lines_.reserve(coords_.capacity());
    return n;
  }

  // Reads a node tag and records it; `what` names the node in messages.
  template <class What>
  void add_node_tag(const What& what, long long lo, long long hi, LineNumber header_line) {
    const Token token = data([&] { return "the tag of " + what(); });
    const auto tag = parse_number<long long>(token.text);
    if (tag.status == Parse::not_a_number)
      fail(token.line, "expected an integer for the tag of " + what() + ", found " + quoted(token.text));
    if (tag.status == Parse::out_of_range || tag.value < 1)
      fail(token.line, "node tag " + number_text(token.text) + " is not a positive integer");
    if (tag.value < lo || tag.value > hi)
      fail(token.line, "node tag " + number_text(token.text) + " is outside the range [" +
                           std::to_string(lo) + ", " + std::to_string(hi) + "] announced on line " +
                           std::to_string(header_line));
    node_tags_.push_back(tag.value);
    node_lines_.push_back(token.line);
  }

  // Reads x y z of the node with tag `tag`.
  void add_node_coordinates(long long tag) {
    Vec3 x;
    for (int c = 0; c < 3; ++c) {
      const auto what = [&] { return "coordinate " + std::string(kAxis[c]) + " of node " + std::to_string(tag); };
      const Token token = data([&] { return "a number for " + what(); });
      const auto value = parse_number<double>(token.text);
      if (value.status == Parse::not_a_number)
        fail(token.line, "expected a number for " + what() + ", found " + quoted(token.text));
      if (value.status == Parse::out_of_range)
        fail(token.line, what() + " is out of the range of a double (" + quoted(token.text) + ")");
      if (!std::isfinite(value.value))
        fail(token.line, what() + " is not a finite number (" + quoted(token.text) + ")");
      x[c] = value.value;
    }
    coords_.push_back(x);
  }

  // Sorts the tags for node_index() and fails at the first tag (in file
  // order) that repeats an earlier one. A sorted vector rather than a hash
  // map: chosen tags cannot make it slow.
  void index_node_tags() {
    sorted_tags_.resize(node_tags_.size());
    for (std::size_t i = 0; i < node_tags_.size(); ++i) sorted_tags_[i] = {node_tags_[i], static_cast<int>(i)};
    std::sort(sorted_tags_.begin(), sorted_tags_.end());
    int repeat = -1, original = -1;
    for (std::size_t i = 1, first = 0; i < sorted_tags_.size(); ++i) {
      if (sorted_tags_[i].first != sorted_tags_[i - 1].first) {
        first = i;
      } else if (repeat < 0 || sorted_tags_[i].second < repeat) {
        repeat = sorted_tags_[i].second;
        original = sorted_tags_[first].second;
      }
    }
    if (repeat >= 0)
      fail(node_lines_[repeat], "node tag " + std::to_string(node_tags_[repeat]) +
                                    " appears twice (first on line " +
                                    std::to_string(node_lines_[original]) + ")");
  }

  // The index of the node with tag `tag`, or -1.
  int node_index(long long tag) const {
    const auto it = std::lower_bound(sorted_tags_.begin(), sorted_tags_.end(),
                                     std::pair<long long, int>(tag, std::numeric_limits<int>::min()));
    return it != sorted_tags_.end() && it->first == tag ? it->second : -1;
  }

  // 2.2: "tag x y z" per node.
  void read_nodes_22(const Token& keyword) {
    const long long n = node_count("the number of nodes after '$Nodes'");
    constexpr long long kAny = std::numeric_limits<long long>::max();
    for (long long i = 1; i <= n; ++i) {
      add_node_tag([&] { return "node " + std::to_string(i) + " of " + std::to_string(n); }, 1, kAny,
                   keyword.line);
      add_node_coordinates(node_tags_.back());
    }
    index_node_tags();
    expect_end("Nodes", std::to_string(n) + " nodes");
  }

  // 4.1: a header "blocks nodes minTag maxTag", then per entity block
  // "dim entity parametric count", the block's tags, then its coordinates
  // (with the parametric ones, if any).
  void read_nodes_41(const Token& keyword) {
    const long long blocks = next_count("the number of entity blocks after '$Nodes'", "entity block count");
    const LineNumber header_line = tokens_.peek().line;
    const long long n = node_count("the number of nodes in the '$Nodes' header");
    const auto header = [](const char* what) { return [what] { return std::string(what) + " in the '$Nodes' header"; }; };
    const long long min_tag = next_integer(header("the smallest node tag"), 1, std::numeric_limits<long long>::max());
    const long long max_tag = next_integer(header("the largest node tag"), min_tag, std::numeric_limits<long long>::max());
    if (static_cast<unsigned long long>(max_tag - min_tag) < static_cast<unsigned long long>(n - 1))
      fail(header_line, "the " + std::to_string(n) + " nodes cannot have distinct tags in [" +
                            std::to_string(min_tag) + ", " + std::to_string(max_tag) + "]");
    long long read = 0;
    for (long long b = 1; b <= blocks; ++b) {
      const auto block = [&] { return "node entity block " + std::to_string(b) + " of " + std::to_string(blocks); };
      const long long dim = next_integer([&] { return "the entity dimension of " + block(); }, 0, 3);
      next_integer([&] { return "the entity tag of " + block(); }, std::numeric_limits<int>::min(), kIntMax);
      const long long parametric = next_integer([&] { return "the parametric flag of " + block(); }, 0, 1);
      const Token count_token = tokens_.peek();
      const long long count = next_count("the number of nodes of " + block(), "node count");
      if (count > n - read)
        fail(count_token.line, block() + " holds " + std::to_string(count) + " nodes, more than the " +
                                   std::to_string(n - read) + " left of the " + std::to_string(n) +
                                   " announced on line " + std::to_string(header_line));
      const std::size_t first = node_tags_.size();
      for (long long i = 1; i <= count; ++i)
        add_node_tag([&] { return "node " + std::to_string(i) + " of " + block(); }, min_tag, max_tag,
                     header_line);
      const int extra = parametric ? static_cast<int>(dim) : 0;
      for (long long i = 0; i < count; ++i) {
        const long long tag = node_tags_[first + static_cast<std::size_t>(i)];
        add_node_coordinates(tag);
        for (int u = 0; u < extra; ++u)
          next_real([&] { return "parametric coordinate " + std::to_string(u + 1) + " of node " + std::to_string(tag); });
      }
      read += count;
    }
    if (read != n)
      fail(tokens_.peek().line, "the " + std::to_string(blocks) + " entity blocks hold " +
                                    std::to_string(read) + " nodes, but the header on line " +
                                    std::to_string(header_line) + " announces " + std::to_string(n));
    index_node_tags();
    expect_end("Nodes", "the " + std::to_string(n) + " nodes");
    (void)keyword;
  }

  // ---------------------------------------------------------- elements

  long long element_count(const std::string& expected) {
    const Token token = tokens_.peek();
    const long long n = next_count(expected, "element count");
    if (n > kIntMax)
      fail(token.line, "element count " + std::to_string(n) + " is more than the " +
                           std::to_string(kIntMax) + " supported");
    // A tet takes at least 10 bytes: a tag and 4 nodes, each after a separator.
    const std::size_t capacity = tokens_.bytes_left() / 10;
    tets_.reserve(std::min(static_cast<std::size_t>(n), capacity));
    tet_tags_.reserve(tets_.capacity());
    tet_lines_.reserve(tets_.capacity());
    return n;
  }

  const ElementType& element_type(const Token& token) {
    const long long type = integer(token, [] { return std::string("an element type"); },
                                   std::numeric_limits<int>::min(), kIntMax);
    const ElementType* found = find_element_type(type);
    if (!found) fail(token.line, "unknown element type " + std::to_string(type));
    if (found->dim == 3 && found->type != kTet4 && found->type != kTet10)
      fail(token.line, "element type " + std::to_string(type) + " (" + found->name +
                           ") is not supported: only tetrahedra (types 4 and 11) are read");
    return *found;
  }

  // The nodes of one element (after its tag and, in 2.2, its type and tags):
  // every one must be a node of $Nodes; a tet's corners are kept.
  void read_element_nodes(const ElementType& type, long long tag, LineNumber line) {
    Tet tet{};
    for (int k = 0; k < type.nodes; ++k) {
      const Token token = data([&] {
        return std::to_string(type.nodes) + " node tags for element " + std::to_string(tag) + " (" +
               type.name + ")";
      });
      const auto node = parse_number<long long>(token.text);
      if (node.status == Parse::not_a_number)
        fail(token.line, "expected a node tag for node " + std::to_string(k + 1) + " of element " +
                             std::to_string(tag) + ", found " + quoted(token.text));
      const int index = node.status == Parse::ok ? node_index(node.value) : -1;
      if (index < 0)
        fail(token.line, "element " + std::to_string(tag) + " references node " +
                             number_text(token.text) + ", which '$Nodes' does not define");
      if (k < 4) {
        tet[k] = index;
      } else if (type.type == kTet10) {
        if (mid_edge_.empty()) mid_edge_.resize(coords_.size(), 0);
        mid_edge_[static_cast<std::size_t>(index)] = 1;
      }
    }
    if (type.dim != 3) return;
    if (type.type == kTet10 && quadratic_count_++ == 0) quadratic_line_ = line;
    tets_.push_back(tet);
    tet_tags_.push_back(tag);
    tet_lines_.push_back(line);
  }

  template <class What>
  std::pair<long long, LineNumber> element_tag(const What& what) {
    const Token token = data([&] { return "the tag of " + what(); });
    return {integer(token, [&] { return "the tag of " + what(); }, 1, std::numeric_limits<long long>::max()),
            token.line};
  }

  // 2.2: "tag type ntags tag... node..." per element.
  void read_elements_22(const Token& keyword) {
    const long long n = element_count("the number of elements after '$Elements'");
    for (long long i = 1; i <= n; ++i) {
      const auto entry = [&] { return "element " + std::to_string(i) + " of " + std::to_string(n); };
      const auto tagged = element_tag(entry);  // no structured binding: clang 14 cannot capture one
      const long long tag = tagged.first;
      const LineNumber line = tagged.second;
      const ElementType& type = element_type(data([&] { return "the type of " + entry(); }));
      const Token tags_token = data([&] { return "the number of tags of " + entry(); });
      const long long tags = parse_count(tags_token, tokens_.bytes_left(), source_,
                                         "the number of tags of " + entry(), "tag count");
      for (long long t = 0; t < tags; ++t)
        next_integer([&] { return "a tag of element " + std::to_string(tag); },
                     std::numeric_limits<int>::min(), kIntMax);
      read_element_nodes(type, tag, line);
    }
    element_total_ = n;
    expect_end("Elements", std::to_string(n) + " elements");
    (void)keyword;
  }

  // 4.1: a header "blocks elements minTag maxTag", then per entity block
  // "dim entity type count" and "tag node..." per element.
  void read_elements_41(const Token& keyword) {
    const long long blocks =
        next_count("the number of entity blocks after '$Elements'", "entity block count");
    const LineNumber header_line = tokens_.peek().line;
    const long long n = element_count("the number of elements in the '$Elements' header");
    const auto header = [](const char* what) { return [what] { return std::string(what) + " in the '$Elements' header"; }; };
    const long long min_tag = next_integer(header("the smallest element tag"), 0, std::numeric_limits<long long>::max());
    next_integer(header("the largest element tag"), min_tag, std::numeric_limits<long long>::max());
    long long read = 0;
    for (long long b = 1; b <= blocks; ++b) {
      const auto block = [&] { return "element entity block " + std::to_string(b) + " of " + std::to_string(blocks); };
      const long long dim = next_integer([&] { return "the entity dimension of " + block(); }, 0, 3);
      next_integer([&] { return "the entity tag of " + block(); }, std::numeric_limits<int>::min(), kIntMax);
      const ElementType& type = element_type(data([&] { return "the element type of " + block(); }));
      if (type.dim != dim)
        fail(tokens_.last_line(), std::string("element type ") + std::to_string(type.type) + " (" +
                                      type.name + ") in " + block() + " of dimension " +
                                      std::to_string(dim));
      const Token count_token = tokens_.peek();
      const long long count = next_count("the number of elements of " + block(), "element count");
      if (count > n - read)
        fail(count_token.line, block() + " holds " + std::to_string(count) + " elements, more than the " +
                                   std::to_string(n - read) + " left of the " + std::to_string(n) +
                                   " announced on line " + std::to_string(header_line));
      for (long long i = 1; i <= count; ++i) {
        const auto tagged = element_tag([&] { return "element " + std::to_string(i) + " of " + block(); });
        read_element_nodes(type, tagged.first, tagged.second);
      }
      read += count;
    }
    if (read != n)
      fail(tokens_.peek().line, "the " + std::to_string(blocks) + " entity blocks hold " +
                                    std::to_string(read) + " elements, but the header on line " +
                                    std::to_string(header_line) + " announces " + std::to_string(n));
    element_total_ = n;
    expect_end("Elements", "the " + std::to_string(n) + " elements");
    (void)keyword;
  }

  // ---------------------------------------------------------- the mesh

  TetMesh build() {
    if (tets_.empty())
      fail(elements_line_, "no tetrahedra (element type 4 or 11) among the " +
                               std::to_string(element_total_) + " elements of '$Elements'");
    TetMesh mesh;
    mesh.vertices = std::move(coords_);
    mesh.tets = std::move(tets_);
    const std::size_t count = mesh.vertices.size();
    const std::vector<int> kept = drop_mid_edge_nodes(mesh, mid_edge_);
    if (quadratic_count_ > 0)
      warn(warnings_, source_, quadratic_line_,
           quadratic_warning(quadratic_count_, "10-node tetrahedron (element type 11)",
                             "10-node tetrahedra (element type 11)", count - kept.size()));
    const Naming naming{[this](int t) { return "element " + std::to_string(tet_tags_[t]); },
                        [this, &kept](int v) { return "node " + std::to_string(node_tags_[kept[v]]); }};
    validate_located(mesh, source_, tet_lines_, elements_line_, naming);
    return mesh;
  }

  Tokenizer tokens_;
  const std::string& source_;
  std::vector<std::string>* warnings_;
  int version_ = 0;  // 2 (2.0 to 2.2) or 4 (4.1)
  LineNumber nodes_line_ = 0;
  LineNumber elements_line_ = 0;
  LineNumber physical_names_line_ = 0;
  LineNumber entities_line_ = 0;
  // Nodes in file order, their tags and lines; the index of each tag.
  std::vector<Vec3> coords_;
  std::vector<long long> node_tags_;
  std::vector<LineNumber> node_lines_;
  std::vector<std::pair<long long, int>> sorted_tags_;  // (tag, index), by tag
  // Tets in file order with their element tags and lines.
  std::vector<Tet> tets_;
  std::vector<long long> tet_tags_;
  std::vector<LineNumber> tet_lines_;
  long long element_total_ = 0;
  long long quadratic_count_ = 0;
  LineNumber quadratic_line_ = 0;
  std::vector<char> mid_edge_;  // per node: a mid-edge node of a 10-node tet
};

}  // namespace

TetMesh read_gmsh(std::istream& in, const std::string& source, std::vector<std::string>* warnings) {
  const std::string text = mesh_io_detail::read_all(in, source);
  return GmshReader(text, source, warnings).read();
}

}  // namespace bbfem
