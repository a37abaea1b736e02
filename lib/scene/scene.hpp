// The JSON scene file of `bbfem run` (schema in the README): parsed into
// plain structs and validated completely before any work starts.
#pragma once

#include <bbfem/fem/model_spec.hpp>
#include <bbfem/mesh/tet_mesh.hpp>

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace bbfem {

struct MeshSpec {
  enum class Kind { box, file, surface } kind = Kind::box;
  // box
  Eigen::Vector3d size = Eigen::Vector3d(1, 0.1, 0.1);
  std::array<int, 3> cells = {20, 2, 2};
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  BoxSplit split = BoxSplit::kuhn;  // box.split: "kuhn" | "mirrored"
  // file or surface: absolute, or relative to the working directory (already
  // resolved against the scene file's folder by the parser)
  std::string path;
  // surface meshing options (0 = let the mesher choose)
  double cell_size = 0;
  double facet_size = 0;
  double facet_distance = 0;
  int seed = 0;
  // a .veg file: "file" applies its materials (its regions, before the
  // scene's material.regions); "scene" (default) leaves them unused
  enum class Materials { scene, file } materials = Materials::scene;
};

struct ProbeSpec {
  std::string name;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

struct InitialSpec {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> angular_velocity;  // {"angular": [...]}
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  // initial.twist: the rest shape rotated about the line through `point`
  // along `axis` (unit after parsing) by angle_per_length * (X - point).axis
  // radians, before `scale` is applied (a twisted bar released from rest).
  struct Twist {
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    double angle_per_length = 0;  // rad/m
  };
  std::optional<Twist> twist;
};

struct IntegratorSpec {
  enum class Method { static_solve, implicit_euler, ida, arkode, generalized_alpha } method = Method::static_solve;
  // implicit-euler and generalized-alpha (newton: implicit-euler only;
  // generalized-alpha always runs full Newton)
  double dt = 1e-3;
  enum class Newton { linearized, full } newton = Newton::linearized;
  double tol = 1e-8;
  int max_newton_iterations = 20;  // static: StaticOptions' default (50), set by the parser
  // generalized-alpha: the spectral radius at infinite frequency, in [0, 1]
  double rho_inf = 0.9;
  // fixed-step methods: a failed step is retried as two halves, down to
  // dt / 2^max_step_cuts
  int max_step_cuts = 5;
  // ... and a step that fails at dt / 2^max_step_cuts is taken by the
  // method's fallback (implicit Euler: the linearized step)
  bool fallback_step = true;
  // ida / arkode
  double rtol = 1e-6;
  double atol = 1e-9;           // displacement tolerance [m]
  double atol_velocity = 0;     // velocity tolerance [m/s]; 0: the default rule (velocity_tolerance.hpp)
  int max_order = 2;
  std::string table = "ARKODE_ESDIRK436L2SA_6_3_4";
  double max_step = 0;  // 0: no limit
  double min_step = 0;  // the step floor; 0: none
  // ida / arkode / fixed-step methods: the step budget of the whole run
  int max_steps = 1000000;
  // static with a nonlinear material: nominal load increments (see the
  // README's static method; cut automatically when Newton fails)
  int load_steps = 1;
  // all nonlinear methods
  enum class Tangent { warped, exact, projected } tangent = Tangent::exact;
  // every method: the solver of the n x n effective matrix (the stiffness
  // for static), automatic (default: "auto", the rule of
  // linalg/solver_choice.hpp on the DOF count and the tangent's symmetry),
  // KLU or CHOLMOD (supernodal Cholesky, with an LU fallback for indefinite
  // matrices); pcg: preconditioned conjugate gradients (MINRES / GMRES where
  // indefinite / unsymmetric); ida / arkode only: full2n, SUNDIALS' KLU on
  // the full 2n x 2n Jacobian (the reference).
  enum class LinearSolver { automatic, klu, cholmod, pcg, full2n } linear_solver = LinearSolver::automatic;
  // linear_solver pcg (or auto when it picks pcg): its preconditioner; auto
  // is jacobi for the time integrators and, for static, amg when bbfem has
  // hypre, else ic.
  enum class Preconditioner { automatic, amg, ic, jacobi } preconditioner = Preconditioner::automatic;
  // implicit-euler (full Newton) and generalized-alpha: a Newton matrix set
  // up at every iteration, or lagged (kept over the iterations of a step
  // while Newton converges fast: NewtonOptions::lag_ratio)
  enum class NewtonMatrix { every_iteration, lagged } newton_matrix = NewtonMatrix::lagged;
};

struct TimeSpec {
  double end = 1.0;
  double output_every = 0.01;
};

struct OutputSpec {
  bool vtu = false;
};

/// The sweeps of `bbfem compare` (the scene's "compare" block; `bbfem run`
/// ignores it). An empty list means the default that compare derives from
/// the scene (README, "Error against run time").
struct CompareSpec {
  std::vector<IntegratorSpec::Method> methods;  // "methods"; empty: all four time integrators
  std::vector<IntegratorSpec::Newton> newton;   // "implicit-euler": {"newton": [...], "dt": [...]}
  std::vector<double> implicit_euler_dt;
  std::vector<double> rho_inf;                  // "generalized-alpha": {"rho_inf": [...], "dt": [...]}
  std::vector<double> generalized_alpha_dt;
  std::vector<int> max_order;                   // "ida": {"max_order": [...], "rtol": [...]}
  std::vector<double> ida_rtol;
  std::vector<std::string> table;               // "arkode": {"table": [...], "rtol": [...]}
  std::vector<double> arkode_rtol;
  double reference_rtol = 0;                    // "reference": {"rtol": r}; 0: compare's default
  int repeats = 3;                              // "repeats": runs shorter than 1 s, median of this many
};

struct Scene {
  std::string source;  // the scene file's path, for messages
  MeshSpec mesh;
  int degree = 2;
  MaterialSpec material;
  double damping_mass = 0;       // damping.mass (alpha of D = alpha M + beta K)
  double damping_stiffness = 0;  // damping.stiffness (beta)
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
  TimeFunction gravity_scale;  // gravity at time t is gravity_scale(t) gravity (1 by default)
  std::vector<FixedSpec> fixed;
  std::vector<LoadSpec> loads;
  InitialSpec initial;
  IntegratorSpec integrator;
  TimeSpec time;
  std::vector<ProbeSpec> probes;
  OutputSpec output;
  CompareSpec compare;
  /// The scene's JSON after the overrides, without `output`, dumped with
  /// sorted keys: what a checkpoint's scene fingerprint is taken of.
  std::string canonical;
  /// Every key that determines the solution (all but integrator, output and
  /// compare) as canonical JSON text, after --set: a cache key for results.
  std::string solution_json;
};

/// Reads and validates a scene file. `overrides` are `key.path=value`
/// strings from the command line (`--set`), applied to the JSON before
/// validation, in order; a value is parsed as JSON, and taken as a string if
/// that fails. The value `null` removes the key (or array element); removing
/// a key the scene does not have changes nothing and adds a note. An
/// override `integrator.method=M` that changes the method drops the
/// integrator keys M does not take (but those set by overrides), with a note
/// naming them; a scene file that mixes methods' keys stays an error.
/// Notes are one line each, without a prefix, appended to `*notes` when it is
/// given (the caller shows them; the library never prints). Throws std::runtime_error with a message naming the file and the
/// key (as a dotted path such as `material.young`) on any problem.
///
/// Messages are one line:
///   `<source>: <key path>: <problem>`    e.g. `a.json: fixed[1].components: ...`
///   `<source>:<line>:<col>: invalid JSON: <reason>`
///   `<source>: cannot open scene file`
///   `--set '\<text\>': \<problem\>`      (a malformed override; no file named)
/// Key paths use `.` for members and `[N]` for array elements, as in --set.
/// Relative mesh paths are resolved against the scene file's folder and
/// lexically normalized; the mesh file itself is not opened here.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {},
                 std::vector<std::string>* notes = nullptr);

/// The same from JSON text; `source` names it in messages and relative mesh
/// paths resolve against `base_dir`.
Scene parse_scene(const std::string& json_text, const std::string& source, const std::string& base_dir,
                  const std::vector<std::string>& overrides = {}, std::vector<std::string>* notes = nullptr);

/// Rejects what this build cannot do yet, naming the key ("... is not
/// supported yet"). Kept apart from parsing so that the parser accepts the
/// whole schema and the runner states what it lacks.
void check_supported(const Scene& scene);

/// The scene file's name of a material model: "linear", "corotational" or
/// "neo-hookean".
std::string material_model_name(MaterialSpec::Model model);

}  // namespace bbfem
