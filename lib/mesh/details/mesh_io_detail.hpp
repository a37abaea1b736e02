// Internal to the mesh readers (mesh_io*.cpp): the one tokenizer they share,
// strict number parsing, message helpers, counts guarded against the bytes
// left, and the validation that reports validate_mesh's refusals at the line
// of the offending tetrahedron. Not installed API: may change at any time.
#pragma once

#include <bbfem/mesh/tet_mesh.hpp>

#include <algorithm>
#include <charconv>
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

namespace bbfem::mesh_io_detail {

using LineNumber = long long;

// ------------------------------------------------------------ characters

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}
inline bool is_alpha(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }
inline char to_lower(char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; }

/// Equal ignoring ASCII case.
bool iequals(std::string_view a, std::string_view b);

/// A letter, then letters, digits or '_': such a token that is not a known
/// keyword is reported as an unknown keyword, anything else as garbage.
bool looks_like_keyword(std::string_view token);

/// The token as it may appear in a one-line message: at most `max_chars`
/// bytes of it, with non-printable bytes (binary garbage, a NUL) as \xNN and
/// '\\' and '\'' escaped; "..." when cut.
std::string shown(std::string_view token, std::size_t max_chars = 20);

/// shown() in single quotes.
std::string quoted(std::string_view token);

/// A token that parsed as a number: shown whole unless absurdly long, since a
/// cut number would read as a different one.
std::string number_text(std::string_view token);

/// "1 point", "3 points".
inline std::string plural(long long n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

/// The lower-case extension of `path` ("" when none), e.g. ".msh".
std::string lower_extension(const std::string& path);

// ------------------------------------------------------------ numbers

enum class Parse { ok, not_a_number, out_of_range };

template <class T>
struct Number {
  Parse status;
  T value;
};

/// std::from_chars instead of strtod/strtoll: it ignores the C locale, needs
/// no NUL-terminated copy, and checking that it ends at the token's end makes
/// it strict ("1.0abc", or "1.5" for an integer, are not numbers). A leading
/// '+' (which from_chars does not take) is dropped first. "nan" and "inf"
/// parse as doubles: callers reject them where they must be finite.
template <class T>
Number<T> parse_number(std::string_view token) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-' && token[1] != '+')
    token.remove_prefix(1);
  T value{};
  const char* const end = token.data() + token.size();
  const auto [stop, error] = std::from_chars(token.data(), end, value);
  if (error == std::errc::result_out_of_range && stop == end) return {Parse::out_of_range, value};
  if (error != std::errc() || stop != end || token.empty()) return {Parse::not_a_number, value};
  return {Parse::ok, value};
}

/// Appends a number in the C locale: doubles with 17 significant digits, so
/// that reading them back gives the same bits.
template <class T>
void append_number(std::string& out, T value) {
  char buffer[32];
  std::to_chars_result result;
  if constexpr (std::is_floating_point_v<T>)
    result = std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 17);
  else
    result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

// ------------------------------------------------------------ tokens

struct Token {
  std::string_view text;  // empty at the end of the input
  LineNumber line = 1;
  bool at_end() const { return text.empty(); }
};

/// "end of file" or the quoted token.
std::string describe(const Token& token);

/// Splits a text into whitespace-separated tokens and knows the line of each.
/// With `hash_comments`, '#' starts a comment that runs to the end of the
/// line (and ends a token). Only '\n' ends a line, so CRLF files count lines
/// right and the '\r' is just whitespace. At the end it returns an empty
/// token carrying the line of the last real one: that is where a truncated
/// file stops. Copying it is cheap (a view and three integers), which is how
/// peek() works.
class Tokenizer {
 public:
  explicit Tokenizer(std::string_view text, bool hash_comments = true, LineNumber first_line = 1)
      : text_(text), hash_comments_(hash_comments), line_(first_line), last_line_(first_line) {}

  Token next();
  Token peek() const {
    Tokenizer copy = *this;
    return copy.next();
  }

  /// Bytes not read yet: a bound on how many entries the rest can hold.
  std::size_t bytes_left() const { return text_.size() - pos_; }

  /// The line of the last token returned by next().
  LineNumber last_line() const { return last_line_; }

  enum class Quoted { ok, none, unterminated };
  /// After the last token: skips spaces and tabs (not the end of the line);
  /// if a '"' follows, stores the text up to the next '"' of the same line in
  /// `out`, moves past it and returns ok; `unterminated` when the line ends
  /// first, `none` (nothing consumed) when no '"' follows on the line.
  Quoted quoted_on_line(std::string_view& out);

 private:
  void skip_blanks_and_comments();

  std::string_view text_;
  std::size_t pos_ = 0;
  bool hash_comments_;
  LineNumber line_;
  LineNumber last_line_;
};

// ------------------------------------------------------------ errors

/// Throws std::runtime_error("<source>:<line>: <what>").
[[noreturn]] void fail_at(const std::string& source, LineNumber line, const std::string& what);

/// Appends "<source>:<line>: warning: <what>" to `warnings` (when not null).
void warn(std::vector<std::string>* warnings, const std::string& source, LineNumber line,
          const std::string& what);

/// A count token: a non-negative integer no larger than `bytes_left` (an
/// entry takes at least a byte, so a larger count cannot be right and is
/// reported as corrupt rather than allocated). Messages: "expected
/// <expected>, found X", "<what> -4 is negative", "<what> N is larger than
/// the file can hold (B bytes left)".
long long parse_count(const Token& token, std::size_t bytes_left, const std::string& source,
                      const std::string& expected, const std::string& what);

/// The whole stream as a string; throws "<source>: read error" on a bad stream.
std::string read_all(std::istream& in, const std::string& source);

// ------------------------------------------------------------ meshes

/// How a reader names its entries in validation messages.
struct Naming {
  std::function<std::string(int)> tet;     // "tetrahedron 5", "element 12", "cell 3"
  std::function<std::string(int)> vertex;  // "vertex 2", "node 17", "point 0"
};

/// Runs validate_mesh; only when it refuses are the tets examined one by one,
/// so the message names the first offending tet (in file order) and is thrown
/// at its line: "<tet> repeats <vertex>", "<tet> is inverted / has zero
/// volume / is nearly flat (signed volume v)", "<tet> has the same vertices
/// as <tet> (line L)". Anything else validate_mesh finds is reported with its
/// own words at `fallback_line`. `tet_lines` holds the line of each tet.
void validate_located(const TetMesh& mesh, const std::string& source,
                      const std::vector<LineNumber>& tet_lines, LineNumber fallback_line,
                      const Naming& naming);

/// Quadratic tets are read as their corners, and their mid-edge nodes are
/// then no vertices of the mesh: removes the vertices marked in `mid_edge`
/// (one flag per vertex, or empty for none) that no tet uses as a corner.
/// All other vertices, used or not, are kept in their order (as the medit
/// reader keeps them all), and the tets are renumbered. Returns the old index
/// of each vertex kept.
std::vector<int> drop_mid_edge_nodes(TetMesh& mesh, const std::vector<char>& mid_edge);

/// The warning on quadratic tets read as their corners: "<count> <what> read
/// as their 4 corners (<dropped> mid-edge nodes dropped)".
std::string quadratic_warning(long long count, const std::string& one, const std::string& many,
                              std::size_t dropped);

}  // namespace bbfem::mesh_io_detail
