// Scene file parsing and validation. The whole file is checked before any
// work starts, and every message names the file and the key (as a dotted path
// with [N] indices) so that a user can find the mistake without reading code.
#include <bbfem/scene/scene.hpp>
#include <bbfem/fem/static_solver.hpp>
#include <bbfem/util/error.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace bbfem {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Names of the enumerations, shared by the parser and check_supported so that
// messages use the spelling of the scene file.

template <class E>
using NameTable = std::vector<std::pair<const char*, E>>;

using Method = IntegratorSpec::Method;
using Model = MaterialSpec::Model;

const NameTable<Method> kMethods = {{"static", Method::static_solve},
                                    {"implicit-euler", Method::implicit_euler},
                                    {"ida", Method::ida},
                                    {"arkode", Method::arkode},
                                    {"generalized-alpha", Method::generalized_alpha}};
const NameTable<Model> kModels = {{"linear", Model::linear},
                                  {"corotational", Model::corotational},
                                  {"neo-hookean", Model::neo_hookean}};
const NameTable<IntegratorSpec::Newton> kNewton = {{"linearized", IntegratorSpec::Newton::linearized},
                                                   {"full", IntegratorSpec::Newton::full}};
const NameTable<IntegratorSpec::Tangent> kTangents = {{"warped", IntegratorSpec::Tangent::warped},
                                                       {"exact", IntegratorSpec::Tangent::exact},
                                                       {"projected", IntegratorSpec::Tangent::projected}};
const NameTable<IntegratorSpec::LinearSolver> kLinearSolvers = {
    {"auto", IntegratorSpec::LinearSolver::automatic},
    {"klu", IntegratorSpec::LinearSolver::klu},
    {"cholmod", IntegratorSpec::LinearSolver::cholmod},
    {"pcg", IntegratorSpec::LinearSolver::pcg},
    {"full2n", IntegratorSpec::LinearSolver::full2n}};
const NameTable<IntegratorSpec::Preconditioner> kPreconditioners = {
    {"auto", IntegratorSpec::Preconditioner::automatic},
    {"amg", IntegratorSpec::Preconditioner::amg},
    {"ic", IntegratorSpec::Preconditioner::ic},
    {"jacobi", IntegratorSpec::Preconditioner::jacobi}};
const NameTable<IntegratorSpec::NewtonMatrix> kNewtonMatrices = {
    {"every-iteration", IntegratorSpec::NewtonMatrix::every_iteration},
    {"lagged", IntegratorSpec::NewtonMatrix::lagged}};
const NameTable<MeshSpec::Materials> kMeshMaterials = {{"scene", MeshSpec::Materials::scene},
                                                        {"file", MeshSpec::Materials::file}};
const NameTable<BoxSplit> kBoxSplits = {{"kuhn", BoxSplit::kuhn}, {"mirrored", BoxSplit::mirrored}};
const NameTable<MaterialSpec::Corotation> kCorotations = {{"consistent", MaterialSpec::Corotation::consistent},
                                                          {"paper", MaterialSpec::Corotation::paper}};

template <class E>
std::string name_of(const NameTable<E>& table, E value) {
  for (const auto& [name, v] : table)
    if (v == value) return name;
  return "?";
}

// Which integrator keys each method reads; a key of another method is an
// error because it would otherwise be silently ignored ("method" and
// "tangent" apply to all).
bool applies_to(Method method, const std::string& key) {
  using Keys = std::vector<std::string>;
  static const Keys common = {"method", "tangent"};
  static const std::vector<std::pair<Method, Keys>> by_method = {
      {Method::static_solve, {"tol", "max_newton_iterations", "load_steps", "linear_solver", "preconditioner"}},
      {Method::implicit_euler, {"dt", "newton", "tol", "max_newton_iterations", "max_step_cuts", "fallback_step",
                                "linear_solver", "preconditioner", "max_steps", "newton_matrix"}},
      {Method::ida, {"rtol", "atol", "atol_velocity", "max_order", "max_step", "min_step", "max_steps",
                     "linear_solver", "preconditioner"}},
      {Method::arkode, {"rtol", "atol", "atol_velocity", "table", "max_step", "min_step", "max_steps",
                        "linear_solver", "preconditioner"}},
      {Method::generalized_alpha, {"dt", "rho_inf", "tol", "max_newton_iterations", "max_step_cuts", "linear_solver",
                                   "preconditioner", "max_steps", "newton_matrix"}}};
  const auto in = [&](const Keys& keys) { return std::find(keys.begin(), keys.end(), key) != keys.end(); };
  if (in(common)) return true;
  for (const auto& [m, keys] : by_method)
    if (m == method) return in(keys);
  return false;
}

// ---------------------------------------------------------------------------
// Messages

std::string join(std::initializer_list<const char*> words) {
  std::string s;
  for (const char* w : words) s += (s.empty() ? "" : ", ") + std::string(w);
  return s;
}

// A short description of a JSON value for "got ..." (long values cut, so a
// message stays one readable line). Scalars are shown with their type ("got
// number 2.0", "got string \"2\"", "got boolean true") so that 2 and "2"
// read differently; null is its own type's name and is shown once ("got
// null").
std::string describe(const json& v) {
  if (v.is_array()) return "an array of " + std::to_string(v.size()) + " elements";
  if (v.is_object()) return "an object";
  if (v.is_null()) return "null";
  std::string text = v.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(v.type_name()) + " " + text;
}

// A number computed or defaulted (not the user's literal): shortest
// round-trip form, without the ".0" that nlohmann adds to whole numbers.
std::string format_number(double x) {
  std::string s = json(x).dump();
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}

// Where a value sits: the file and the key path, for messages.
class Where {
 public:
  Where(std::string source, std::string path) : source_(std::move(source)), path_(std::move(path)) {}

  Where key(const std::string& k) const {
    // A key with control characters is shown quoted and escaped, so that the
    // message stays on one line.
    const bool plain = std::none_of(k.begin(), k.end(), [](unsigned char c) { return c < 0x20; });
    const std::string shown = plain ? k : json(k).dump();
    return {source_, path_.empty() ? shown : path_ + "." + shown};
  }
  Where index(std::size_t i) const { return {source_, path_ + "[" + std::to_string(i) + "]"}; }

  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(source_ + ": " + (path_.empty() ? "" : path_ + ": ") + problem);
  }

 private:
  std::string source_;
  std::string path_;
};

// A condition on a number with the words that state it in a message.
struct Check {
  std::function<bool(double)> ok;
  std::string what;  // completes "must be ..."
};

const Check any_number{[](double) { return true; }, ""};
const Check positive{[](double x) { return x > 0; }, "> 0"};
const Check non_negative{[](double x) { return x >= 0; }, ">= 0"};
const Check non_zero{[](double x) { return x != 0; }, "non-zero"};
const Check poisson_range{[](double x) { return x > -1 && x < 0.5; }, "in (-1, 0.5)"};
const Check unit_half_open{[](double x) { return x >= 0 && x < 1; }, "in [0, 1)"};
const Check unit_closed{[](double x) { return x >= 0 && x <= 1; }, "in [0, 1]"};

// ---------------------------------------------------------------------------
// Reading single values

double read_number(const json& v, const Where& at, const Check& check) {
  if (!v.is_number()) at.fail("expected a number, got " + describe(v));
  const double x = v.get<double>();
  // The parser rejects overflowing literals, but values also arrive from
  // --set and from code, so the guard stays here.
  if (!std::isfinite(x)) at.fail("must be a finite number");
  if (!check.ok(x)) at.fail("must be " + check.what + ", got " + v.dump());
  return x;
}

// Integers must be written as JSON integers ("2.0" is a float and rejected)
// and are range-checked in 64 bits before narrowing, so that a huge value is
// reported instead of wrapping.
int read_integer(const json& v, const Where& at, int lo, int hi = INT_MAX) {
  if (!v.is_number_integer()) at.fail("expected an integer, got " + describe(v));
  // nlohmann stores non-negative literals as unsigned: beyond INT64_MAX only
  // "too big" is possible.
  const bool huge = v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(INT64_MAX);
  const std::int64_t x = huge ? INT64_MAX : v.get<std::int64_t>();
  if (x > hi && hi == INT_MAX) at.fail("is too large for an integer, got " + v.dump());
  if (x < lo || x > hi) {
    const std::string range = hi == INT_MAX ? ">= " + std::to_string(lo)
                                            : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    at.fail("must be an integer " + range + ", got " + v.dump());
  }
  return static_cast<int>(x);
}

std::string read_string(const json& v, const Where& at) {
  if (!v.is_string()) at.fail("expected a string, got " + describe(v));
  std::string s = v.get<std::string>();
  if (s.empty()) at.fail("must not be empty");
  return s;
}

Eigen::Vector3d read_vec3(const json& v, const Where& at, const Check& check) {
  if (!v.is_array() || v.size() != 3) at.fail("expected an array of 3 numbers, got " + describe(v));
  Eigen::Vector3d x;
  for (std::size_t i = 0; i < 3; ++i) x[i] = read_number(v[i], at.index(i), check);
  return x;
}

template <class E>
E read_choice(const json& v, const Where& at, const NameTable<E>& table) {
  std::string expected;
  for (const auto& [name, value] : table) {
    if (v.is_string() && v.get<std::string>() == name) return value;
    expected += (expected.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  }
  at.fail("must be one of " + expected + ", got " + describe(v));
}

// ---------------------------------------------------------------------------
// Reader: one JSON object and its key path. Getters leave the output alone
// when the key is absent, so the struct's defaults are the schema's defaults.

class Reader {
 public:
  Reader(const json& object, Where where) : j_(object), at_(std::move(where)) {
    if (!j_.is_object()) at_.fail("expected an object, got " + describe(j_));
  }

  const Where& at() const { return at_; }
  bool has(const char* key) const { return j_.contains(key); }
  const json& operator[](const char* key) const { return j_.at(key); }
  std::vector<std::string> keys() const {
    std::vector<std::string> out;
    for (const auto& item : j_.items()) out.push_back(item.key());
    return out;
  }

  // Every object lists its keys, so a misspelt key is an error instead of a
  // silently ignored setting.
  void allow_only(std::initializer_list<const char*> keys) const {
    for (const std::string& key : this->keys()) {
      const bool known = std::any_of(keys.begin(), keys.end(), [&](const char* k) { return key == k; });
      if (!known) at_.key(key).fail("unknown key (expected one of " + join(keys) + ")");
    }
  }
  void require(const char* key) const {
    if (!has(key)) at_.key(key).fail("is required");
  }

  Reader object(const char* key) const { return Reader(j_.at(key), at_.key(key)); }

  // An array whose elements are objects; an absent key gives no elements.
  std::vector<Reader> objects(const char* key) const {
    std::vector<Reader> out;
    if (!has(key)) return out;
    const json& a = j_.at(key);
    if (!a.is_array()) at_.key(key).fail("expected an array, got " + describe(a));
    for (std::size_t i = 0; i < a.size(); ++i) out.emplace_back(a[i], at_.key(key).index(i));
    return out;
  }

  void number(const char* key, double& out, const Check& check = any_number) const {
    if (has(key)) out = read_number(j_.at(key), at_.key(key), check);
  }
  void number(const char* key, std::optional<double>& out, const Check& check) const {
    if (has(key)) out = read_number(j_.at(key), at_.key(key), check);
  }
  void integer(const char* key, int& out, int lo, int hi = INT_MAX) const {
    if (has(key)) out = read_integer(j_.at(key), at_.key(key), lo, hi);
  }
  void string(const char* key, std::string& out) const {
    if (has(key)) out = read_string(j_.at(key), at_.key(key));
  }
  void boolean(const char* key, bool& out) const {
    if (!has(key)) return;
    const json& v = j_.at(key);
    if (!v.is_boolean()) at_.key(key).fail("expected true or false, got " + describe(v));
    out = v.get<bool>();
  }
  void vec3(const char* key, Eigen::Vector3d& out, const Check& check = any_number) const {
    if (has(key)) out = read_vec3(j_.at(key), at_.key(key), check);
  }
  template <class E>
  void choice(const char* key, E& out, const NameTable<E>& table) const {
    if (has(key)) out = read_choice(j_.at(key), at_.key(key), table);
  }

 private:
  const json& j_;
  Where at_;
};

// ---------------------------------------------------------------------------
// The sections of the scene

std::string resolve(const std::string& base_dir, const std::string& path) {
  fs::path p(path);
  if (p.is_relative() && !base_dir.empty()) p = fs::path(base_dir) / p;
  return p.lexically_normal().string();
}

// Regions (fixed, loads, material regions) must name their box: the default
// zero box would silently select (almost) nothing.
Box read_box(const Reader& owner) {
  owner.require("box");
  const Reader r = owner.object("box");
  r.allow_only({"min", "max"});
  r.require("min");
  r.require("max");
  Box box;
  r.vec3("min", box.min);
  r.vec3("max", box.max);
  for (int c = 0; c < 3; ++c)
    if (box.min[c] > box.max[c])
      r.at().fail("min must be <= max componentwise, got min[" + std::to_string(c) +
                  "] = " + format_number(box.min[c]) + " > max[" + std::to_string(c) +
                  "] = " + format_number(box.max[c]));
  return box;
}

bool is_veg(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".veg";
}

MeshSpec read_mesh(const Reader& r, const std::string& base_dir) {
  r.allow_only({"box", "file", "surface", "cell_size", "facet_size", "facet_distance", "seed", "materials"});
  const int kinds = int(r.has("box")) + int(r.has("file")) + int(r.has("surface"));
  if (kinds != 1) r.at().fail("expected exactly one of \"box\", \"file\", \"surface\"");
  MeshSpec m;
  if (r.has("box")) {
    m.kind = MeshSpec::Kind::box;
    const Reader b = r.object("box");
    b.allow_only({"size", "cells", "origin", "split"});
    b.vec3("size", m.size, positive);
    b.vec3("origin", m.origin);
    b.choice("split", m.split, kBoxSplits);
    if (b.has("cells")) {
      const json& v = b["cells"];
      const Where at = b.at().key("cells");
      if (!v.is_array() || v.size() != 3) at.fail("expected an array of 3 integers, got " + describe(v));
      for (std::size_t i = 0; i < 3; ++i) m.cells[i] = read_integer(v[i], at.index(i), 1);
    }
  } else {
    m.kind = r.has("file") ? MeshSpec::Kind::file : MeshSpec::Kind::surface;
    const char* key = r.has("file") ? "file" : "surface";
    r.string(key, m.path);
    m.path = resolve(base_dir, m.path);
  }
  // The meshing options mean nothing for a given mesh, so they are errors
  // there rather than ignored.
  for (const char* option : {"cell_size", "facet_size", "facet_distance", "seed"})
    if (m.kind != MeshSpec::Kind::surface && r.has(option))
      r.at().key(option).fail("applies only to \"surface\"");
  // A .veg file carries materials; applying them is asked for, never implied.
  if (r.has("materials")) {
    if (m.kind != MeshSpec::Kind::file || !is_veg(m.path))
      r.at().key("materials").fail("applies only to a .veg mesh file (\"file\": \"x.veg\")");
    r.choice("materials", m.materials, kMeshMaterials);
  }
  if (m.kind == MeshSpec::Kind::surface) {
    r.require("cell_size");
    r.number("cell_size", m.cell_size, positive);
    r.number("facet_size", m.facet_size, positive);
    r.number("facet_distance", m.facet_distance, positive);
    r.integer("seed", m.seed, 0);
  }
  return m;
}

MaterialSpec read_material(const Reader& r, const MeshSpec& mesh) {
  r.allow_only({"model", "young", "poisson", "density", "inversion_threshold", "corotation", "quadrature_degree",
                "regions"});
  r.require("model");
  MaterialSpec m;
  r.choice("model", m.model, kModels);
  if (m.model != Model::corotational && r.has("corotation"))
    r.at().key("corotation").fail("applies only to model 'corotational'");
  r.choice("corotation", m.corotation, kCorotations);
  if (m.model != Model::neo_hookean && r.has("quadrature_degree"))
    r.at().key("quadrature_degree").fail("applies only to model 'neo-hookean'");
  r.integer("quadrature_degree", m.quadrature_degree, 0, 5);
  r.number("young", m.young, positive);
  r.number("poisson", m.poisson, poisson_range);
  r.number("density", m.density, positive);
  r.number("inversion_threshold", m.inversion_threshold, unit_half_open);
  for (const Reader& e : r.objects("regions")) {
    e.allow_only({"box", "elements", "young", "poisson", "density"});
    MaterialRegion region;
    if (e.has("elements")) {
      // By element: a set of the .veg mesh by name, or 0-based indices
      // (checked against the mesh when it is read).
      const json& v = e["elements"];
      const Where at = e.at().key("elements");
      if (e.has("box")) at.fail("a region has either \"box\" or \"elements\", not both");
      if (v.is_string()) {
        region.element_set = read_string(v, at);
        if (mesh.kind != MeshSpec::Kind::file || !is_veg(mesh.path))
          at.fail("an element set by name needs a .veg mesh file; give 0-based element indices instead");
      } else if (v.is_array()) {
        region.elements.emplace();
        for (std::size_t i = 0; i < v.size(); ++i) region.elements->push_back(read_integer(v[i], at.index(i), 0));
      } else {
        at.fail("expected a set name or an array of element indices, got " + describe(v));
      }
    } else {
      if (!e.has("box")) e.at().key("box").fail("is required (or \"elements\": a set name or element indices)");
      region.box = read_box(e);
    }
    e.number("young", region.young, positive);
    e.number("poisson", region.poisson, poisson_range);
    e.number("density", region.density, positive);
    m.regions.push_back(region);
  }
  return m;
}

// A piecewise-linear function of time: [[t0, s0], [t1, s1], ...] with
// strictly increasing times, or one number (a constant).
std::vector<std::vector<double>> read_points(const json& v, const Where& at, std::size_t width,
                                             const char* form) {
  if (!v.is_array() || v.empty()) at.fail(std::string("expected an array of points ") + form + ", got " + describe(v));
  std::vector<std::vector<double>> points;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Where p = at.index(i);
    if (!v[i].is_array() || v[i].size() != width) p.fail(std::string("expected a point ") + form + ", got " + describe(v[i]));
    std::vector<double> x;
    for (std::size_t c = 0; c < width; ++c) x.push_back(read_number(v[i][c], p.index(c), any_number));
    if (i > 0 && !(x[0] > points.back()[0]))
      p.fail("the times must increase strictly, got t = " + format_number(x[0]) + " after t = " +
             format_number(points.back()[0]));
    points.push_back(std::move(x));
  }
  return points;
}

TimeFunction read_time_function(const json& v, const Where& at) {
  if (v.is_number()) return TimeFunction::constant(read_number(v, at, any_number));
  std::vector<std::array<double, 2>> points;
  for (const auto& p : read_points(v, at, 2, "[t, s]")) points.push_back({p[0], p[1]});
  return TimeFunction(points);
}

MotionSpec read_motion(const Reader& r) {
  r.allow_only({"translation", "rotation"});
  if (!r.has("translation") && !r.has("rotation")) r.at().fail("expected \"translation\" and/or \"rotation\"");
  MotionSpec m;
  if (r.has("translation")) {
    std::vector<std::array<double, 4>> points;
    for (const auto& p : read_points(r["translation"], r.at().key("translation"), 4, "[t, x, y, z]"))
      points.push_back({p[0], p[1], p[2], p[3]});
    m.translation = translation_path(points, "translation");
  }
  if (r.has("rotation")) {
    const Reader rot = r.object("rotation");
    rot.allow_only({"axis", "center", "angle"});
    rot.require("axis");
    rot.require("angle");
    rot.vec3("axis", m.axis);
    if (!(m.axis.norm() > 0)) rot.at().key("axis").fail("must not be the zero vector");
    rot.vec3("center", m.center);
    std::vector<std::array<double, 2>> points;
    for (const auto& p : read_points(rot["angle"], rot.at().key("angle"), 2, "[t, angle in radians]"))
      points.push_back({p[0], p[1]});
    m.angle = TimeFunction(points);
  }
  return m;
}

std::array<bool, 3> read_components(const json& v, const Where& at) {
  const std::string s = read_string(v, at);
  const std::string axes = "xyz";
  std::array<bool, 3> on = {false, false, false};
  for (char ch : s) {
    const auto c = axes.find(ch);
    if (c == std::string::npos)
      at.fail(std::string("unknown component '") + ch + "' (expected letters from \"xyz\")");
    if (on[c]) at.fail(std::string("repeats component '") + ch + "'");
    on[c] = true;
  }
  return on;
}

void read_initial(const Reader& r, InitialSpec& initial) {
  r.allow_only({"velocity", "scale", "twist"});
  if (r.has("velocity")) {
    const json& v = r["velocity"];
    const Where at = r.at().key("velocity");
    if (v.is_object()) {
      const Reader w(v, at);
      w.allow_only({"angular"});
      w.require("angular");
      initial.angular_velocity = read_vec3(w["angular"], at.key("angular"), any_number);
    } else if (v.is_array()) {
      initial.velocity = read_vec3(v, at, any_number);
    } else {
      at.fail("expected an array of 3 numbers or {\"angular\": [3 numbers]}, got " + describe(v));
    }
  }
  r.vec3("scale", initial.scale, non_zero);
  if (r.has("twist")) {
    const Reader t = r.object("twist");
    t.allow_only({"axis", "point", "angle_per_length"});
    t.require("axis");
    t.require("angle_per_length");
    InitialSpec::Twist twist;
    t.vec3("axis", twist.axis);
    if (!(twist.axis.norm() > 0)) t.at().key("axis").fail("must be a non-zero vector");
    twist.axis.normalize();
    t.vec3("point", twist.point);
    t.number("angle_per_length", twist.angle_per_length);
    initial.twist = twist;
  }
}

// The defaults that depend on the method, before its keys are read (also
// for a scene without an integrator block: method static).
void method_defaults(IntegratorSpec& s) {
  if (s.method == Method::static_solve) s.max_newton_iterations = StaticOptions{}.newton.max_iterations;
}

// A run that needs more steps than its budget allows, whatever happens, is
// refused before any work: a fixed step dt takes ceil(end / dt) steps (less
// the thousandth of a step the clock allows), a largest step max_step at
// least end / max_step.
void check_step_budget(const Scene& s) {
  const IntegratorSpec& in = s.integrator;
  const bool fixed_step = applies_to(in.method, "dt");
  const double step = fixed_step ? in.dt : in.max_step;
  if (!applies_to(in.method, "max_steps") || !(step > 0)) return;
  const double needed = std::ceil(s.time.end / step - 1e-3);
  if (needed <= in.max_steps) return;
  std::ostringstream m;
  m << "time.end / " << (fixed_step ? "dt" : "max_step") << " = " << format_number(s.time.end) << " / "
    << format_number(step) << " needs " << (fixed_step ? "" : "at least ") << format_number(needed)
    << " steps, more than the step budget of " << in.max_steps << "; raise integrator.max_steps or "
    << (fixed_step ? "integrator.dt" : "integrator.max_step");
  Where(s.source, "integrator").key("max_steps").fail(m.str());
}

IntegratorSpec read_integrator(const Reader& r) {
  r.allow_only({"method", "dt", "newton", "tol", "max_newton_iterations", "max_step_cuts", "fallback_step", "rho_inf",
                "rtol", "atol", "atol_velocity", "max_order", "table", "max_step", "min_step", "max_steps",
                "load_steps", "tangent", "linear_solver", "preconditioner", "newton_matrix"});
  r.require("method");
  IntegratorSpec s;
  r.choice("method", s.method, kMethods);
  method_defaults(s);
  for (const std::string& key : r.keys())
    if (!applies_to(s.method, key))
      r.at().key(key).fail("does not apply to method '" + name_of(kMethods, s.method) + "'");
  r.number("dt", s.dt, positive);
  r.choice("newton", s.newton, kNewton);
  r.number("tol", s.tol, positive);
  r.integer("max_newton_iterations", s.max_newton_iterations, 1);
  r.integer("load_steps", s.load_steps, 1);
  r.number("rho_inf", s.rho_inf, unit_closed);
  r.integer("max_step_cuts", s.max_step_cuts, 0, 30);
  r.boolean("fallback_step", s.fallback_step);
  r.number("rtol", s.rtol, positive);
  r.number("atol", s.atol, positive);
  r.number("atol_velocity", s.atol_velocity, positive);
  r.integer("max_order", s.max_order, 1, 5);
  r.string("table", s.table);
  r.number("max_step", s.max_step, non_negative);
  r.number("min_step", s.min_step, non_negative);
  if (s.max_step > 0 && s.min_step > s.max_step)
    r.at().key("min_step").fail("must be <= max_step (" + format_number(s.max_step) + "), got " +
                                format_number(s.min_step));
  r.integer("max_steps", s.max_steps, 1);
  r.choice("tangent", s.tangent, kTangents);
  r.choice("linear_solver", s.linear_solver, kLinearSolvers);
  if (s.linear_solver == IntegratorSpec::LinearSolver::full2n && s.method != Method::ida &&
      s.method != Method::arkode)
    r.at().key("linear_solver").fail("'full2n' applies to methods 'ida' and 'arkode' only, not '" +
                                     name_of(kMethods, s.method) + "'; expected 'auto', 'klu', 'cholmod' or 'pcg'");
  if (r.has("preconditioner")) {
    r.choice("preconditioner", s.preconditioner, kPreconditioners);
    if (s.linear_solver != IntegratorSpec::LinearSolver::pcg && s.linear_solver != IntegratorSpec::LinearSolver::automatic)
      r.at().key("preconditioner").fail("applies to linear_solver 'pcg' and 'auto' only, not '" +
                                        name_of(kLinearSolvers, s.linear_solver) + "'");
  }
  r.choice("newton_matrix", s.newton_matrix, kNewtonMatrices);
  return s;
}

std::vector<ProbeSpec> read_probes(const Reader& top) {
  std::vector<ProbeSpec> probes;
  for (const Reader& e : top.objects("probes")) {
    e.allow_only({"name", "point"});
    e.require("name");
    e.require("point");
    ProbeSpec p;
    e.string("name", p.name);
    // Names become CSV fields and may become file names: keep them plain.
    const bool plain = std::all_of(p.name.begin(), p.name.end(), [](unsigned char c) {
      return std::isalnum(c) || c == '_' || c == '.' || c == '-';
    });
    if (!plain)
      e.at().key("name").fail("must contain only letters, digits, '_', '.', '-', got " + json(p.name).dump());
    for (const ProbeSpec& q : probes)
      if (q.name == p.name) e.at().key("name").fail("duplicate probe name " + json(p.name).dump());
    e.vec3("point", p.point);
    probes.push_back(p);
  }
  return probes;
}

// A non-empty array of values read by `one` (compare's sweeps).
template <class T, class Read>
std::vector<T> read_list(const Reader& r, const char* key, Read one) {
  std::vector<T> out;
  if (!r.has(key)) return out;
  const json& a = r[key];
  const Where at = r.at().key(key);
  if (!a.is_array() || a.empty()) at.fail("expected a non-empty array, got " + describe(a));
  for (std::size_t i = 0; i < a.size(); ++i) out.push_back(one(a[i], at.index(i)));
  return out;
}

CompareSpec read_compare(const Reader& r) {
  r.allow_only({"methods", "implicit-euler", "generalized-alpha", "ida", "arkode", "reference", "repeats"});
  CompareSpec c;
  const auto number = [](const Check& check) {
    return [check](const json& v, const Where& at) { return read_number(v, at, check); };
  };
  c.methods = read_list<Method>(r, "methods", [](const json& v, const Where& at) {
    const Method m = read_choice(v, at, kMethods);
    if (m == Method::static_solve) at.fail("compare needs a time integrator, not 'static'");
    return m;
  });
  if (r.has("implicit-euler")) {
    const Reader m = r.object("implicit-euler");
    m.allow_only({"newton", "dt"});
    c.newton = read_list<IntegratorSpec::Newton>(
        m, "newton", [](const json& v, const Where& at) { return read_choice(v, at, kNewton); });
    c.implicit_euler_dt = read_list<double>(m, "dt", number(positive));
  }
  if (r.has("generalized-alpha")) {
    const Reader m = r.object("generalized-alpha");
    m.allow_only({"rho_inf", "dt"});
    c.rho_inf = read_list<double>(m, "rho_inf", number(unit_closed));
    c.generalized_alpha_dt = read_list<double>(m, "dt", number(positive));
  }
  if (r.has("ida")) {
    const Reader m = r.object("ida");
    m.allow_only({"max_order", "rtol"});
    c.max_order = read_list<int>(m, "max_order", [](const json& v, const Where& at) { return read_integer(v, at, 1, 5); });
    c.ida_rtol = read_list<double>(m, "rtol", number(positive));
  }
  if (r.has("arkode")) {
    const Reader m = r.object("arkode");
    m.allow_only({"table", "rtol"});
    c.table = read_list<std::string>(m, "table", read_string);
    c.arkode_rtol = read_list<double>(m, "rtol", number(positive));
  }
  if (r.has("reference")) {
    const Reader m = r.object("reference");
    m.allow_only({"rtol"});
    m.number("rtol", c.reference_rtol, positive);
  }
  r.integer("repeats", c.repeats, 1, 99);
  return c;
}

Scene read_scene(const json& root, const std::string& source, const std::string& base_dir) {
  const Reader top(root, Where(source, ""));
  top.allow_only({"mesh", "degree", "material", "damping", "gravity", "gravity_scale", "fixed", "loads", "initial",
                  "integrator", "time", "probes", "output", "compare"});
  Scene s;
  s.source = source;
  top.require("mesh");
  s.mesh = read_mesh(top.object("mesh"), base_dir);
  top.integer("degree", s.degree, 1, 2);
  if (top.has("material")) s.material = read_material(top.object("material"), s.mesh);
  if (top.has("damping")) {
    const Reader d = top.object("damping");
    d.allow_only({"mass", "stiffness"});
    d.number("mass", s.damping_mass, non_negative);
    d.number("stiffness", s.damping_stiffness, non_negative);
  }
  top.vec3("gravity", s.gravity);
  if (top.has("gravity_scale")) s.gravity_scale = read_time_function(top["gravity_scale"], top.at().key("gravity_scale"));
  for (const Reader& e : top.objects("fixed")) {
    e.allow_only({"box", "components", "motion"});
    FixedSpec f;
    f.box = read_box(e);
    if (e.has("components")) f.components = read_components(e["components"], e.at().key("components"));
    if (e.has("motion")) {
      if (!(f.components[0] && f.components[1] && f.components[2]))
        e.at().key("motion").fail("a prescribed motion needs all three components clamped (components \"xyz\")");
      f.motion = read_motion(e.object("motion"));
    }
    s.fixed.push_back(f);
  }
  for (const Reader& e : top.objects("loads")) {
    e.allow_only({"box", "total_force", "scale"});
    LoadSpec l;
    l.box = read_box(e);
    e.require("total_force");
    e.vec3("total_force", l.total_force);
    if (e.has("scale")) l.scale = read_time_function(e["scale"], e.at().key("scale"));
    s.loads.push_back(l);
  }
  if (top.has("initial")) {
    read_initial(top.object("initial"), s.initial);
    // The neo-Hookean energy is infinite at J <= 0: no inverted start.
    if (s.material.model == Model::neo_hookean && s.initial.scale.prod() < 0)
      top.object("initial").at().key("scale").fail(
          "an inverted start (an odd number of negative factors) has J < 0, where the 'neo-hookean' material has no "
          "force; expected factors whose product is positive");
  }
  if (top.has("integrator")) {
    const Reader in = top.object("integrator");
    s.integrator = read_integrator(in);
    // The projection clamps a symmetric Hessian; the paper force has none.
    // The neo-Hookean material has no rotation to warp with, and clamps dP/dF.
    const bool neo_hookean = s.material.model == Model::neo_hookean;
    if (s.integrator.tangent == IntegratorSpec::Tangent::projected && !neo_hookean &&
        (s.material.model != Model::corotational || s.material.corotation == MaterialSpec::Corotation::paper))
      in.at().key("tangent").fail(
          "'projected' needs material.model 'corotational' with corotation 'consistent', or 'neo-hookean'");
    if (s.integrator.tangent == IntegratorSpec::Tangent::warped && neo_hookean)
      in.at().key("tangent").fail("'warped' applies only to material.model 'corotational'; expected 'exact' or "
                                  "'projected' with 'neo-hookean'");
  } else {
    method_defaults(s.integrator);
  }
  if (top.has("time")) {
    const Reader t = top.object("time");
    t.allow_only({"end", "output_every"});
    t.number("end", s.time.end, positive);
    t.number("output_every", s.time.output_every, positive);
    if (s.time.output_every > s.time.end)
      t.at().key("output_every").fail("must be <= time.end (" + format_number(s.time.end) + "), got " +
                                      format_number(s.time.output_every));
  }
  check_step_budget(s);
  s.probes = read_probes(top);
  if (top.has("output")) {
    const Reader o = top.object("output");
    o.allow_only({"vtu"});
    o.boolean("vtu", s.output.vtu);
  }
  if (top.has("compare")) s.compare = read_compare(top.object("compare"));
  json solution = root;
  for (const char* key : {"integrator", "output", "compare"}) solution.erase(key);
  s.solution_json = solution.dump();
  return s;
}

// ---------------------------------------------------------------------------
// JSON text and overrides

// nlohmann reports a byte offset; users want line:column. Columns count
// characters, not bytes (UTF-8 continuation bytes are skipped).
std::string line_col(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  std::size_t line = 1, col = 1;
  for (std::size_t i = 0; i < offset; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      col = 1;
    } else if ((c & 0xC0) != 0x80) {
      ++col;
    }
  }
  return std::to_string(line) + ":" + std::to_string(col);
}

json parse_json(const std::string& text, const std::string& source) {
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    // Keep nlohmann's reason but drop its "[json.exception...] parse error
    // at line L, column C: " prefix, whose position is given our way.
    std::string reason = e.what();
    const auto colon = reason.find(": ", reason.find("parse error"));
    if (colon != std::string::npos) reason = reason.substr(colon + 2);
    throw InputError(source + ":" + line_col(text, e.byte == 0 ? 0 : e.byte - 1) +
                             ": invalid JSON: " + reason);
  } catch (const json::exception& e) {
    // Number overflow (out_of_range.406: "number overflow parsing '1e999'")
    // carries no position; find the literal in the text instead.
    std::string reason = e.what();
    const auto bracket = reason.find("] ");
    if (bracket != std::string::npos) reason = reason.substr(bracket + 2);
    std::string where;
    const auto q = reason.find('\'');
    if (q != std::string::npos) {
      const std::string literal = reason.substr(q + 1, reason.rfind('\'') - q - 1);
      const auto at = text.find(literal);
      if (!literal.empty() && at != std::string::npos) where = ":" + line_col(text, at);
    }
    throw InputError(source + where + ": invalid JSON: " + reason);
  }
}

// One step of a key path: an object key or an array index.
struct PathStep {
  std::string key;  // empty for an index
  std::size_t index = 0;
};

// `a.b[2].c` -> a, b, [2], c. Returns false on malformed paths.
bool split_key_path(const std::string& path, std::vector<PathStep>& steps) {
  std::size_t i = 0;
  while (true) {
    const std::size_t start = i;
    while (i < path.size() && path[i] != '.' && path[i] != '[' && path[i] != ']') ++i;
    if (i == start) return false;
    steps.push_back({path.substr(start, i - start), 0});
    while (i < path.size() && path[i] == '[') {
      const std::size_t digits = ++i;
      while (i < path.size() && std::isdigit(static_cast<unsigned char>(path[i]))) ++i;
      if (i == digits || i - digits > 9 || i == path.size() || path[i] != ']') return false;
      steps.push_back({"", std::stoul(path.substr(digits, i - digits))});
      ++i;
    }
    if (i == path.size()) return true;
    if (path[i] != '.') return false;
    ++i;
  }
}

// One parsed --set: the key path and the JSON value (null: remove the key).
struct Override {
  std::string text;
  std::vector<PathStep> steps;
  json value;
};

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  Override o{text, {}, nullptr};
  if (eq == std::string::npos || !split_key_path(text.substr(0, eq), o.steps))
    throw InputError("--set '" + text + "': expected key.path=value");
  // A value that is not JSON is a string, so `material.model=linear` needs no
  // shell-escaped quotes. Literals that overflow a double also become strings
  // and are then rejected by validation.
  const std::string value_text = text.substr(eq + 1);
  o.value = json::parse(value_text, nullptr, /*allow_exceptions=*/false);
  if (o.value.is_discarded()) o.value = value_text;
  return o;
}

// Applies one override; returns a note for the user, or "". `key=null`
// removes the key (or the array element); removing what is not there
// changes nothing and says so in the note, so that a script can unset a key
// whether or not the scene has it.
std::string apply_override(json& root, const Override& o, const std::string& source) {
  const auto fail = [&](const std::string& problem) {
    throw InputError("--set '" + o.text + "': " + problem);
  };
  const bool remove = o.value.is_null();
  json* node = &root;
  std::string walked;
  for (std::size_t k = 0; k < o.steps.size(); ++k) {
    const PathStep& step = o.steps[k];
    const bool last = k + 1 == o.steps.size();
    const std::string before = walked;
    if (!step.key.empty()) {
      walked += (walked.empty() ? "" : ".") + step.key;
      if (remove && (node->is_null() || (node->is_object() && !node->contains(step.key))))
        return "--set " + o.text + ": " + source + " has no " + walked + " (nothing removed)";
      if (node->is_null()) *node = json::object();
      if (!node->is_object()) fail(before + " is not an object");
      if (remove && last) {
        node->erase(step.key);
        return "";
      }
      node = &(*node)[step.key];
    } else {
      walked += "[" + std::to_string(step.index) + "]";
      if (remove && (node->is_null() || (node->is_array() && step.index >= node->size())))
        return "--set " + o.text + ": " + source + " has no " + walked + " (nothing removed)";
      if (node->is_null()) *node = json::array();
      if (!node->is_array()) fail(before + " is not an array");
      // Appending one element is allowed so that `probes[0].name=...` works
      // on a scene without probes; anything further is surely a typo.
      if (step.index > node->size())
        fail(walked + ": index out of range (" + before + " has " + std::to_string(node->size()) + " elements)");
      if (remove && last) {
        node->erase(step.index);
        return "";
      }
      if (step.index == node->size()) node->push_back(nullptr);
      node = &(*node)[step.index];
    }
  }
  *node = o.value;
  return "";
}

// `--set integrator.method=M` that changes the method drops the integrator
// keys M does not take (a scene file that mixes keys stays an error: only
// an override is a request to switch). Keys that an override set itself
// are kept, so `--set integrator.dt=...` with a method that has no dt is
// still reported. Returns the note naming what was dropped, or "".
std::string drop_keys_of_other_method(json& root, const json& method_before, const std::vector<Override>& overrides) {
  const Override* switch_override = nullptr;
  std::vector<std::string> set_keys;
  for (const Override& o : overrides) {
    if (o.steps.size() < 2 || o.steps[0].key != "integrator" || o.steps[1].key.empty()) continue;
    if (o.steps.size() == 2 && o.steps[1].key == "method") switch_override = &o;
    else set_keys.push_back(o.steps[1].key);
  }
  if (!switch_override || !root.contains("integrator") || !root["integrator"].is_object()) return "";
  json& in = root["integrator"];
  if (!in.contains("method") || !in["method"].is_string() || in["method"] == method_before) return "";
  Method method{};
  bool known = false;
  for (const auto& [name, m] : kMethods)
    if (in["method"] == name) {
      method = m;
      known = true;
    }
  if (!known) return "";  // validation names the unknown method
  std::vector<std::string> dropped;
  for (const auto& item : in.items())
    if (!applies_to(method, item.key()) &&
        std::find(set_keys.begin(), set_keys.end(), item.key()) == set_keys.end())
      dropped.push_back(item.key());
  if (dropped.empty()) return "";
  std::string note = "--set " + switch_override->text + " drops ";
  for (std::size_t k = 0; k < dropped.size(); ++k) {
    in.erase(dropped[k]);
    note += (k ? ", integrator." : "integrator.") + dropped[k];
  }
  return note + " (not " + name_of(kMethods, method) + " keys)";
}

[[noreturn, maybe_unused]] void unsupported(const Scene& scene, const std::string& key, const std::string& what) {
  throw InputError(scene.source + ": " + key + ": " + what + " is not supported yet");
}

}  // namespace

Scene parse_scene(const std::string& json_text, const std::string& source, const std::string& base_dir,
                  const std::vector<std::string>& overrides, std::vector<std::string>* notes) {
  json root = parse_json(json_text, source);
  // Checked before the overrides so that they never meet a non-object root.
  if (!root.is_object()) Where(source, "").fail("expected a JSON object at the top level, got " + describe(root));
  std::vector<Override> parsed;
  for (const std::string& text : overrides) parsed.push_back(parse_override(text));
  const json method_before = root.contains("integrator") && root["integrator"].is_object()
                                 ? root["integrator"].value("method", json())
                                 : json();
  std::vector<std::string> said;
  for (const Override& o : parsed)
    if (std::string note = apply_override(root, o, source); !note.empty()) said.push_back(std::move(note));
  if (std::string note = drop_keys_of_other_method(root, method_before, parsed); !note.empty())
    said.push_back(std::move(note));
  Scene scene = read_scene(root, source, base_dir);
  // Output choices and compare's sweeps do not change the state a checkpoint holds.
  root.erase("output");
  root.erase("compare");
  scene.canonical = root.dump();
  if (notes) notes->insert(notes->end(), said.begin(), said.end());
  return scene;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides,
                 std::vector<std::string>* notes) {
  std::error_code ec;
  std::ifstream in;
  // A directory opens as a stream on Linux but reads nothing.
  if (!fs::is_directory(path, ec)) in.open(path, std::ios::binary);
  if (!in.is_open()) throw InputError(path + ": cannot open scene file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot open scene file");
  return parse_scene(text.str(), path, fs::path(path).parent_path().string(), overrides, notes);
}

// What this build cannot run yet. One line per missing feature: delete the
// line when the feature lands.
void check_supported(const Scene& s) {
  const IntegratorSpec& in = s.integrator;
  if (in.method != Method::static_solve) return;
  // What only a time-dependent run uses is an error rather than ignored.
  const auto not_static = [&](const std::string& key) {
    throw InputError(s.source + ": " + key + ": does not apply to method 'static'");
  };
  if (s.damping_mass != 0) not_static("damping.mass");
  if (s.damping_stiffness != 0) not_static("damping.stiffness");
  const auto& angular = s.initial.angular_velocity;
  if (!s.initial.velocity.isZero(0) || (angular && !angular->isZero(0))) not_static("initial.velocity");
  if (s.initial.scale != Eigen::Vector3d::Ones()) not_static("initial.scale");
  if (s.initial.twist) not_static("initial.twist");
}

std::string material_model_name(MaterialSpec::Model model) { return name_of(kModels, model); }

}  // namespace bbfem
