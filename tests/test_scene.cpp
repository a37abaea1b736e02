// Scene file parsing: values, defaults, path resolution, --set overrides, and
// one error per validation rule (each message must name the key and the
// problem), plus what check_supported rejects.
#include <bbfem/scene/scene.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

namespace {

using namespace bbfem;
namespace fs = std::filesystem;

const std::string kData = BBFEM_TEST_DATA_DIR;

// The error message of parsing `text` (as "a.json"), or "" when it parses.
std::string parse_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scene(text, "a.json", "", overrides);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// The check_supported message for a scene, or "" when it is supported.
std::string support_error(const std::string& text) {
  const Scene s = parse_scene(text, "a.json", "");
  try {
    check_supported(s);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

const std::string kBox = R"("mesh": {"box": {}})";

// A scene with the minimal mesh and the given further top-level members.
std::string with(const std::string& members) { return "{" + kBox + ", " + members + "}"; }

TEST(Scene, FullSceneParsesWithTheRightValues) {
  const Scene s = load_scene(kData + "/scenes/full.json");
  EXPECT_EQ(s.source, kData + "/scenes/full.json");
  EXPECT_EQ(s.mesh.kind, MeshSpec::Kind::box);
  EXPECT_EQ(s.mesh.size, Eigen::Vector3d(1.0, 0.1, 0.1));
  EXPECT_EQ(s.mesh.cells, (std::array<int, 3>{20, 2, 2}));
  EXPECT_EQ(s.mesh.origin, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.degree, 2);
  EXPECT_EQ(s.material.model, MaterialSpec::Model::linear);
  EXPECT_EQ(s.material.young, 1e6);
  EXPECT_EQ(s.material.poisson, 0.3);
  EXPECT_EQ(s.material.density, 1000);
  EXPECT_EQ(s.damping_mass, 0);
  EXPECT_EQ(s.damping_stiffness, 0);
  EXPECT_EQ(s.gravity, Eigen::Vector3d(0, 0, -9.81));
  ASSERT_EQ(s.fixed.size(), 1u);
  EXPECT_EQ(s.fixed[0].box.min, Eigen::Vector3d(-1e-9, -1, -1));
  EXPECT_EQ(s.fixed[0].box.max, Eigen::Vector3d(1e-9, 1, 1));
  EXPECT_EQ(s.fixed[0].components, (std::array<bool, 3>{true, true, true}));
  ASSERT_EQ(s.loads.size(), 1u);
  EXPECT_EQ(s.loads[0].box.min, Eigen::Vector3d(0.999, -1, -1));
  EXPECT_EQ(s.loads[0].total_force, Eigen::Vector3d(0, 0, -10));
  EXPECT_EQ(s.initial.velocity, Eigen::Vector3d::Zero());
  EXPECT_FALSE(s.initial.angular_velocity);
  EXPECT_EQ(s.initial.scale, Eigen::Vector3d::Ones());
  EXPECT_EQ(s.integrator.method, IntegratorSpec::Method::static_solve);
  EXPECT_EQ(s.integrator.tol, 1e-10);
  EXPECT_EQ(s.time.end, 1.0);
  EXPECT_EQ(s.time.output_every, 0.01);
  ASSERT_EQ(s.probes.size(), 1u);
  EXPECT_EQ(s.probes[0].name, "tip");
  EXPECT_EQ(s.probes[0].point, Eigen::Vector3d(1.0, 0.05, 0.05));
  EXPECT_TRUE(s.output.vtu);
  EXPECT_NO_THROW(check_supported(s));
}

TEST(Scene, AbsentKeysKeepTheDefaults) {
  // The literal defaults, not the struct's own (which would agree with any
  // change to it). Those the README documents are marked "README".
  const Scene s = parse_scene(R"({"mesh": {"box": {}}})", "a.json", "");
  EXPECT_EQ(s.mesh.size, Eigen::Vector3d(1, 0.1, 0.1));
  EXPECT_EQ(s.mesh.cells, (std::array<int, 3>{20, 2, 2}));
  EXPECT_EQ(s.mesh.origin, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.mesh.split, BoxSplit::kuhn);  // README
  EXPECT_EQ(s.degree, 2);  // README
  EXPECT_EQ(s.material.model, MaterialSpec::Model::linear);
  EXPECT_EQ(s.material.young, 1e6);
  EXPECT_EQ(s.material.poisson, 0.3);
  EXPECT_EQ(s.material.density, 1000.0);
  EXPECT_EQ(s.material.inversion_threshold, 0.0);  // README
  EXPECT_EQ(s.material.corotation, MaterialSpec::Corotation::consistent);  // README
  EXPECT_TRUE(s.material.regions.empty());
  EXPECT_EQ(s.gravity, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.damping_mass, 0.0);
  EXPECT_EQ(s.damping_stiffness, 0.0);
  EXPECT_TRUE(s.fixed.empty());
  EXPECT_TRUE(s.loads.empty());
  EXPECT_TRUE(s.probes.empty());
  EXPECT_EQ(s.initial.scale, Eigen::Vector3d::Ones());
  EXPECT_EQ(s.initial.velocity, Eigen::Vector3d::Zero());
  EXPECT_FALSE(s.initial.angular_velocity);
  EXPECT_EQ(s.integrator.method, IntegratorSpec::Method::static_solve);
  EXPECT_EQ(s.integrator.dt, 1e-3);
  EXPECT_EQ(s.integrator.newton, IntegratorSpec::Newton::linearized);
  EXPECT_EQ(s.integrator.tol, 1e-8);
  EXPECT_EQ(s.integrator.max_newton_iterations, 50);  // static's (README)
  EXPECT_EQ(s.integrator.load_steps, 1);  // README
  EXPECT_EQ(s.integrator.rtol, 1e-6);
  EXPECT_EQ(s.integrator.atol, 1e-9);  // README
  EXPECT_EQ(s.integrator.max_order, 2);  // README
  EXPECT_EQ(s.integrator.table, "ARKODE_ESDIRK436L2SA_6_3_4");  // README
  EXPECT_EQ(s.integrator.max_step, 0.0);
  EXPECT_EQ(s.integrator.atol_velocity, 0.0);  // README: the default rule
  EXPECT_EQ(s.integrator.min_step, 0.0);       // README: no floor
  EXPECT_EQ(s.integrator.max_steps, 1000000);  // README
  EXPECT_EQ(s.integrator.tangent, IntegratorSpec::Tangent::exact);  // README
  EXPECT_EQ(s.integrator.linear_solver, IntegratorSpec::LinearSolver::automatic);  // README
  EXPECT_EQ(s.integrator.newton_matrix, IntegratorSpec::NewtonMatrix::lagged);     // README
  EXPECT_EQ(s.time.end, 1.0);
  EXPECT_EQ(s.time.output_every, 0.01);
  EXPECT_FALSE(s.output.vtu);
  EXPECT_NO_THROW(check_supported(s));
}

TEST(Scene, OtherMethodsAndOptionalFieldsParse) {
  const Scene s = parse_scene(R"({
    "mesh": {"surface": "part.off", "cell_size": 0.1, "facet_size": 0.2, "facet_distance": 0.01, "seed": 7},
    "degree": 1,
    "material": {"model": "corotational", "inversion_threshold": 0.25, "corotation": "paper",
                 "regions": [{"box": {"min": [0, 0, 0], "max": [1, 1, 1]}, "young": 2e6}]},
    "fixed": [{"box": {"min": [0, 0, 0], "max": [0, 1, 1]}, "components": "zx"}],
    "initial": {"velocity": {"angular": [0, 0, 1]}, "scale": [1, 1, -1]},
    "integrator": {"method": "arkode", "rtol": 1e-8, "table": "ARKODE_SDIRK_2_1_2", "max_step": 0.5,
                   "tangent": "exact"}
  })", "a.json", "");
  EXPECT_EQ(s.mesh.kind, MeshSpec::Kind::surface);
  EXPECT_EQ(s.mesh.path, "part.off");
  EXPECT_EQ(s.mesh.cell_size, 0.1);
  EXPECT_EQ(s.mesh.facet_size, 0.2);
  EXPECT_EQ(s.mesh.facet_distance, 0.01);
  EXPECT_EQ(s.mesh.seed, 7);
  EXPECT_EQ(s.degree, 1);
  EXPECT_EQ(s.material.model, MaterialSpec::Model::corotational);
  EXPECT_EQ(s.material.inversion_threshold, 0.25);
  EXPECT_EQ(s.material.corotation, MaterialSpec::Corotation::paper);
  ASSERT_EQ(s.material.regions.size(), 1u);
  EXPECT_EQ(s.material.regions[0].young, 2e6);
  EXPECT_FALSE(s.material.regions[0].poisson);
  EXPECT_EQ(s.fixed[0].components, (std::array<bool, 3>{true, false, true}));
  ASSERT_TRUE(s.initial.angular_velocity);
  EXPECT_EQ(*s.initial.angular_velocity, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(s.initial.scale, Eigen::Vector3d(1, 1, -1));
  EXPECT_EQ(s.integrator.method, IntegratorSpec::Method::arkode);
  EXPECT_EQ(s.integrator.rtol, 1e-8);
  EXPECT_EQ(s.integrator.table, "ARKODE_SDIRK_2_1_2");
  EXPECT_EQ(s.integrator.max_step, 0.5);
  EXPECT_EQ(s.integrator.tangent, IntegratorSpec::Tangent::exact);

  const Scene e = parse_scene(with(R"("integrator": {"method": "implicit-euler", "dt": 0.01,
      "newton": "full", "max_newton_iterations": 5})"), "a.json", "");
  EXPECT_EQ(e.integrator.method, IntegratorSpec::Method::implicit_euler);
  EXPECT_EQ(e.integrator.dt, 0.01);
  EXPECT_EQ(e.integrator.newton, IntegratorSpec::Newton::full);
  EXPECT_EQ(e.integrator.max_newton_iterations, 5);
  EXPECT_EQ(e.integrator.max_step_cuts, 5);  // defaults
  EXPECT_TRUE(e.integrator.fallback_step);
  const Scene c = parse_scene(with(R"("integrator": {"method": "implicit-euler", "max_step_cuts": 0,
      "fallback_step": false})"), "a.json", "");
  EXPECT_EQ(c.integrator.max_step_cuts, 0);
  EXPECT_FALSE(c.integrator.fallback_step);

  const Scene g = parse_scene(with(R"("integrator": {"method": "generalized-alpha", "dt": 0.002, "rho_inf": 0.5,
      "tol": 1e-9, "max_newton_iterations": 7, "tangent": "warped", "linear_solver": "cholmod"})"), "a.json", "");
  EXPECT_EQ(g.integrator.method, IntegratorSpec::Method::generalized_alpha);
  EXPECT_EQ(g.integrator.dt, 0.002);
  EXPECT_EQ(g.integrator.rho_inf, 0.5);
  EXPECT_EQ(g.integrator.tol, 1e-9);
  EXPECT_EQ(g.integrator.max_newton_iterations, 7);
  EXPECT_EQ(g.integrator.tangent, IntegratorSpec::Tangent::warped);
  EXPECT_EQ(g.integrator.linear_solver, IntegratorSpec::LinearSolver::cholmod);
  EXPECT_EQ(parse_scene(with(R"("integrator": {"method": "generalized-alpha"})"), "a.json", "").integrator.rho_inf,
            0.9);  // the default

  const Scene i = parse_scene(with(R"("integrator": {"method": "ida", "atol": 1e-12, "max_order": 5,
      "atol_velocity": 1e-6, "min_step": 1e-9, "max_step": 1e-3, "max_steps": 5000})"), "a.json", "");
  EXPECT_EQ(i.integrator.method, IntegratorSpec::Method::ida);
  EXPECT_EQ(i.integrator.atol, 1e-12);
  EXPECT_EQ(i.integrator.max_order, 5);
  EXPECT_EQ(i.integrator.atol_velocity, 1e-6);
  EXPECT_EQ(i.integrator.min_step, 1e-9);
  EXPECT_EQ(i.integrator.max_steps, 5000);

  const Scene a = parse_scene(with(R"("integrator": {"method": "arkode", "atol_velocity": 2e-3, "max_steps": 7})"),
                              "a.json", "");
  EXPECT_EQ(a.integrator.atol_velocity, 2e-3);
  EXPECT_EQ(a.integrator.max_steps, 7);
  // A fixed step that fits the budget exactly (time.end 1 / dt 0.25 = 4 steps).
  const Scene b = parse_scene(with(R"("integrator": {"method": "implicit-euler", "dt": 0.25, "max_steps": 4},
      "time": {"end": 1, "output_every": 0.5})"), "a.json", "");
  EXPECT_EQ(b.integrator.max_steps, 4);
}

TEST(Scene, StaticLoadStepsAndMethodDefaults) {
  const Scene s = parse_scene(with(R"("material": {"model": "corotational"},
      "integrator": {"method": "static", "load_steps": 8, "tol": 1e-9, "tangent": "projected"})"), "a.json", "");
  EXPECT_EQ(s.integrator.load_steps, 8);
  EXPECT_EQ(s.integrator.tol, 1e-9);
  EXPECT_EQ(s.integrator.max_newton_iterations, 50);  // static's default
  EXPECT_EQ(s.integrator.tangent, IntegratorSpec::Tangent::projected);
  // The static default does not leak into implicit Euler, given or not.
  EXPECT_EQ(parse_scene(with(R"("integrator": {"method": "implicit-euler"})"), "a.json", "")
                .integrator.max_newton_iterations,
            20);
  EXPECT_EQ(parse_scene(with(R"("integrator": {"method": "static"})"), "a.json", "", {"integrator.method=implicit-euler"})
                .integrator.max_newton_iterations,
            20);
  EXPECT_EQ(parse_scene(with(R"("integrator": {"method": "static", "max_newton_iterations": 7})"), "a.json", "")
                .integrator.max_newton_iterations,
            7);
}

TEST(Scene, LinearSolverOfEveryMethod) {
  const auto solver_of = [](const std::string& integrator) {
    return parse_scene(R"({"mesh": {"box": {}}, "material": {"model": "linear"}, "integrator": )" + integrator + "}",
                       "a.json", "")
        .integrator.linear_solver;
  };
  EXPECT_EQ(solver_of(R"({"method": "ida"})"), IntegratorSpec::LinearSolver::automatic);
  EXPECT_EQ(solver_of(R"({"method": "ida", "linear_solver": "full2n"})"), IntegratorSpec::LinearSolver::full2n);
  EXPECT_EQ(solver_of(R"({"method": "arkode", "linear_solver": "klu"})"), IntegratorSpec::LinearSolver::klu);
  EXPECT_EQ(solver_of(R"({"method": "arkode", "linear_solver": "full2n"})"), IntegratorSpec::LinearSolver::full2n);
  for (const char* method : {"static", "implicit-euler", "ida", "arkode", "generalized-alpha"}) {
    SCOPED_TRACE(method);
    const std::string m = std::string(R"({"method": ")") + method + '"';
    EXPECT_EQ(solver_of(m + "}"), IntegratorSpec::LinearSolver::automatic);
    EXPECT_EQ(solver_of(m + R"(, "linear_solver": "auto"})"), IntegratorSpec::LinearSolver::automatic);
    EXPECT_EQ(solver_of(m + R"(, "linear_solver": "klu"})"), IntegratorSpec::LinearSolver::klu);
    EXPECT_EQ(solver_of(m + R"(, "linear_solver": "cholmod"})"), IntegratorSpec::LinearSolver::cholmod);
    EXPECT_EQ(solver_of(m + R"(, "linear_solver": "pcg"})"), IntegratorSpec::LinearSolver::pcg);
  }
}

TEST(Scene, PreconditionerOfThePcgSolver) {
  const auto read = [](const std::string& integrator) {
    return parse_scene(R"({"mesh": {"box": {}}, "material": {"model": "linear"}, "integrator": )" + integrator + "}",
                       "a.json", "")
        .integrator;
  };
  for (const char* method : {"static", "implicit-euler", "ida", "arkode", "generalized-alpha"}) {
    SCOPED_TRACE(method);
    const std::string m = std::string(R"({"method": ")") + method + R"(", "linear_solver": "pcg")";
    EXPECT_EQ(read(m + "}").preconditioner, IntegratorSpec::Preconditioner::automatic);
    EXPECT_EQ(read(m + R"(, "preconditioner": "auto"})").preconditioner, IntegratorSpec::Preconditioner::automatic);
    EXPECT_EQ(read(m + R"(, "preconditioner": "amg"})").preconditioner, IntegratorSpec::Preconditioner::amg);
    EXPECT_EQ(read(m + R"(, "preconditioner": "ic"})").preconditioner, IntegratorSpec::Preconditioner::ic);
    EXPECT_EQ(read(m + R"(, "preconditioner": "jacobi"})").preconditioner, IntegratorSpec::Preconditioner::jacobi);
  }
}

TEST(Scene, NewtonMatrixOfTheFixedStepMethods) {
  const auto matrix_of = [](const std::string& integrator) {
    return parse_scene(R"({"mesh": {"box": {}}, "integrator": )" + integrator + "}", "a.json", "")
        .integrator.newton_matrix;
  };
  for (const char* method : {"implicit-euler", "generalized-alpha"}) {
    SCOPED_TRACE(method);
    const std::string m = std::string(R"({"method": ")") + method + '"';
    EXPECT_EQ(matrix_of(m + "}"), IntegratorSpec::NewtonMatrix::lagged);
    EXPECT_EQ(matrix_of(m + R"(, "newton_matrix": "lagged"})"), IntegratorSpec::NewtonMatrix::lagged);
    EXPECT_EQ(matrix_of(m + R"(, "newton_matrix": "every-iteration"})"), IntegratorSpec::NewtonMatrix::every_iteration);
  }
}

TEST(Scene, BoxSplitParses) {
  EXPECT_EQ(parse_scene(R"({"mesh": {"box": {"split": "mirrored"}}})", "a.json", "").mesh.split, BoxSplit::mirrored);
  EXPECT_EQ(parse_scene(R"({"mesh": {"box": {"split": "kuhn"}}})", "a.json", "").mesh.split, BoxSplit::kuhn);
}

TEST(Scene, RelativeMeshPathsResolveAgainstTheSceneFolder) {
  const Scene s = load_scene(kData + "/scenes/mesh_file.json");
  EXPECT_EQ(s.mesh.kind, MeshSpec::Kind::file);
  EXPECT_EQ(s.mesh.path, (fs::path(kData) / "meshes" / "beam.msh").lexically_normal().string());
  EXPECT_EQ(s.mesh.path.find(".."), std::string::npos);

  const auto path_of = [](const std::string& mesh, const std::string& base) {
    return parse_scene(R"({"mesh": )" + mesh + "}", "a.json", base).mesh.path;
  };
  EXPECT_EQ(path_of(R"({"file": "../m/beam.msh"})", "runs/scenes"), "runs/m/beam.msh");
  EXPECT_EQ(path_of(R"({"file": "./beam.vtu"})", "scenes"), "scenes/beam.vtu");
  EXPECT_EQ(path_of(R"({"file": "beam.msh"})", ""), "beam.msh");
  EXPECT_EQ(path_of(R"({"file": "/data//beam.msh"})", "scenes"), "/data/beam.msh");
  EXPECT_EQ(path_of(R"({"surface": "part.stl", "cell_size": 1})", "scenes"), "scenes/part.stl");
}

TEST(Scene, LoadSceneReportsFileProblems) {
  try {
    load_scene(kData + "/scenes/no_such_scene.json");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), kData + "/scenes/no_such_scene.json: cannot open scene file");
  }
  try {
    load_scene(kData + "/scenes");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), kData + "/scenes: cannot open scene file");
  }
  try {
    load_scene(kData + "/scenes/syntax_error.json");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(kData + "/scenes/syntax_error.json:4:1: invalid JSON: ", 0), 0u) << m;
  }
}

TEST(Scene, OverridesApplyBeforeValidation) {
  const Scene s = load_scene(kData + "/scenes/full.json",
                             {"material.young=2.5e6", "probes[0].point=[1,0,0]", "probes[1].name=mid",
                              "probes[1].point=[0.5, 0.05, 0.05]", "material.model=corotational",
                              "mesh.box.cells=[4,1,1]", "integrator={\"method\": \"ida\"}",
                              "integrator.rtol=1e-8", "time.end=2", "output.vtu=false"});
  EXPECT_EQ(s.material.young, 2.5e6);
  EXPECT_EQ(s.material.model, MaterialSpec::Model::corotational);  // string fallback
  ASSERT_EQ(s.probes.size(), 2u);
  EXPECT_EQ(s.probes[0].point, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(s.probes[1].name, "mid");
  EXPECT_EQ(s.mesh.cells, (std::array<int, 3>{4, 1, 1}));
  EXPECT_EQ(s.integrator.method, IntegratorSpec::Method::ida);  // later overrides see earlier ones
  EXPECT_EQ(s.integrator.rtol, 1e-8);
  EXPECT_EQ(s.time.end, 2.0);
  EXPECT_FALSE(s.output.vtu);
}

TEST(Scene, OverridesCreateMissingObjects) {
  const Scene s = parse_scene(R"({"mesh": {"box": {}}})", "a.json", "",
                              {"material.regions[0].box.min=[0,0,0]", "material.regions[0].box.max=[1,1,1]",
                               "material.model=linear", "damping.mass=0.5", "probes[0].name=a.b-c_1",
                               "probes[0].point=[0,0,0]", "material.regions[0].poisson=0.1"});
  ASSERT_EQ(s.material.regions.size(), 1u);
  EXPECT_EQ(s.material.regions[0].box.max, Eigen::Vector3d(1, 1, 1));
  EXPECT_EQ(s.material.regions[0].poisson, 0.1);
  EXPECT_EQ(s.damping_mass, 0.5);
  EXPECT_EQ(s.probes[0].name, "a.b-c_1");
}

TEST(Scene, OverrideValuesThatAreNotJsonAreStrings) {
  // "1e-8x" is not JSON, so it is the string "1e-8x" and the normal error names the key.
  EXPECT_EQ(parse_error(with(R"("integrator": {"method": "implicit-euler"})"), {"integrator.dt=1e-8x"}),
            "a.json: integrator.dt: expected a number, got string \"1e-8x\"");
  EXPECT_EQ(parse_error(with(R"("probes": [{"name": "p", "point": [0, 0, 0]}])"), {"probes[0].point=[1,0"}),
            "a.json: probes[0].point: expected an array of 3 numbers, got string \"[1,0\"");
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}})", {"degree=3"}), "a.json: degree: must be an integer in [1, 2], got 3");
  const Scene s = parse_scene(with(R"("integrator": {"method": "arkode"})"), "a.json", "",
                              {"integrator.table=ARKODE_ARK2_DIRK_3_1_2"});
  EXPECT_EQ(s.integrator.table, "ARKODE_ARK2_DIRK_3_1_2");
}

TEST(Scene, MalformedOverridesAreErrors) {
  const std::string ok = R"({"mesh": {"box": {}}, "degree": 2, "probes": []})";
  for (const std::string bad : {"xyz", "=1", ".a=1", "a.=1", "a..b=1", "a[=1", "a[x]=1", "a[1=1", "[0]=1",
                                "a]=1", "a[0]b=1"})
    EXPECT_EQ(parse_error(ok, {bad}), "--set '" + bad + "': expected key.path=value") << bad;
  EXPECT_EQ(parse_error(ok, {"degree.x=1"}), "--set 'degree.x=1': degree is not an object");
  EXPECT_EQ(parse_error(ok, {"degree[0]=1"}), "--set 'degree[0]=1': degree is not an array");
  EXPECT_EQ(parse_error(ok, {"probes[1].name=a"}),
            "--set 'probes[1].name=a': probes[1]: index out of range (probes has 0 elements)");
}

// ---------------------------------------------------------------------------
// One malformed scene per rule: the message must contain `expected`.

struct Malformed {
  const char* name;
  std::string text;
  std::string expected;
};

std::ostream& operator<<(std::ostream& os, const Malformed& m) { return os << m.name; }

class MalformedScene : public testing::TestWithParam<Malformed> {};

TEST_P(MalformedScene, NamesTheKeyAndTheProblem) {
  const Malformed& m = GetParam();
  const std::string message = parse_error(m.text);
  EXPECT_NE(message.find(m.expected), std::string::npos)
      << "scene:    " << m.text << "\nmessage:  " << message << "\nexpected: " << m.expected;
  EXPECT_EQ(message.rfind("a.json", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

const std::string kRegion = R"("box": {"min": [0, 0, 0], "max": [1, 1, 1]})";

std::string material(const std::string& members) {
  return with(R"("material": {"model": "linear", )" + members + "}");
}
std::string integrator(const std::string& method, const std::string& members) {
  return with(R"("integrator": {"method": ")" + method + "\", " + members + "}");
}

const Malformed kMalformed[] = {
    // top level and JSON syntax
    {"unknown_top_key", with(R"("frobnicate": 1)"),
     "a.json: frobnicate: unknown key (expected one of mesh, degree, material, damping, gravity, gravity_scale, fixed, "
     "loads, initial, integrator, time, probes, output, compare)"},
    {"top_not_object", "[1, 2]", "a.json: expected a JSON object at the top level, got an array of 2 elements"},
    {"syntax_trailing_comma", "{\n  \"mesh\": {\"box\": {}},\n  \"degree\": 2,\n}",
     "a.json:4:1: invalid JSON: syntax error while parsing object key - unexpected '}'"},
    {"syntax_bad_literal", "{\"mesh\": {\"box\": {}}, \"output\": {\"vtu\": tru}}", "a.json:1:44: invalid JSON: syntax error while parsing value - invalid literal"},
    {"syntax_unterminated", "{\"mesh\":\n  {\"box\": {\"size\": [1, 1,", "a.json:2:26: invalid JSON: syntax error while parsing value - unexpected end of input"},
    {"syntax_empty", "", "a.json:1:1: invalid JSON: syntax error while parsing value - unexpected end of input"},
    {"syntax_column_counts_characters", "{\"é\": x}", "a.json:1:7: invalid JSON:"},
    {"number_overflow", "{\"mesh\": {\"box\": {}},\n \"gravity\": [0, 0, 1e999]}",
     "a.json:2:20: invalid JSON: number overflow parsing '1e999'"},
    // mesh
    {"mesh_missing", R"({"degree": 2})", "a.json: mesh: is required"},
    {"mesh_not_object", R"({"mesh": "box"})", "a.json: mesh: expected an object, got string \"box\""},
    {"mesh_none", R"({"mesh": {}})", R"(a.json: mesh: expected exactly one of "box", "file", "surface")"},
    {"mesh_two", R"({"mesh": {"box": {}, "file": "a.msh"}})", R"(mesh: expected exactly one of "box", "file", "surface")"},
    {"mesh_unknown_key", R"({"mesh": {"box": {}, "refine": 2}})", "mesh.refine: unknown key (expected one of box, file"},
    {"box_unknown_key", R"({"mesh": {"box": {"sizes": [1, 1, 1]}}})",
     "mesh.box.sizes: unknown key (expected one of size, cells, origin, split)"},
    {"box_split_unknown", R"({"mesh": {"box": {"split": "diagonal"}}})",
     R"(mesh.box.split: must be one of "kuhn", "mirrored", got string "diagonal")"},
    {"box_size_length", R"({"mesh": {"box": {"size": [1, 1]}}})",
     "mesh.box.size: expected an array of 3 numbers, got an array of 2 elements"},
    {"box_size_zero", R"({"mesh": {"box": {"size": [1, 0, 1]}}})", "mesh.box.size[1]: must be > 0, got 0"},
    {"box_size_type", R"({"mesh": {"box": {"size": 1}}})", "mesh.box.size: expected an array of 3 numbers, got number 1"},
    {"box_origin_string", R"({"mesh": {"box": {"origin": [0, "0", 0]}}})",
     "mesh.box.origin[1]: expected a number, got string \"0\""},
    {"box_cells_zero", R"({"mesh": {"box": {"cells": [0, 1, 1]}}})", "mesh.box.cells[0]: must be an integer >= 1, got 0"},
    {"box_cells_float", R"({"mesh": {"box": {"cells": [1, 1, 2.5]}}})",
     "mesh.box.cells[2]: expected an integer, got number 2.5"},
    {"box_cells_too_big", R"({"mesh": {"box": {"cells": [1, 99999999999, 1]}}})",
     "mesh.box.cells[1]: is too large for an integer, got 99999999999"},
    {"box_cells_huge_unsigned", R"({"mesh": {"box": {"cells": [18446744073709551615, 1, 1]}}})",
     "mesh.box.cells[0]: is too large for an integer"},
    {"box_cells_length", R"({"mesh": {"box": {"cells": [1, 1, 1, 1]}}})",
     "mesh.box.cells: expected an array of 3 integers"},
    {"file_empty", R"({"mesh": {"file": ""}})", "mesh.file: must not be empty"},
    {"file_number", R"({"mesh": {"file": 3}})", "mesh.file: expected a string, got number 3"},
    {"surface_no_cell_size", R"({"mesh": {"surface": "a.off"}})", "mesh.cell_size: is required"},
    {"surface_cell_size_zero", R"({"mesh": {"surface": "a.off", "cell_size": 0}})", "mesh.cell_size: must be > 0, got 0"},
    {"surface_facet_size", R"({"mesh": {"surface": "a.off", "cell_size": 1, "facet_size": -1}})",
     "mesh.facet_size: must be > 0, got -1"},
    {"surface_facet_distance", R"({"mesh": {"surface": "a.off", "cell_size": 1, "facet_distance": 0}})",
     "mesh.facet_distance: must be > 0, got 0"},
    {"surface_seed_negative", R"({"mesh": {"surface": "a.off", "cell_size": 1, "seed": -1}})",
     "mesh.seed: must be an integer >= 0, got -1"},
    {"surface_option_with_box", R"({"mesh": {"box": {}, "cell_size": 1}})", "mesh.cell_size: applies only to \"surface\""},
    // degree
    {"degree_three", with(R"("degree": 3)"), "a.json: degree: must be an integer in [1, 2], got 3"},
    {"degree_fraction", with(R"("degree": 2.5)"), "degree: expected an integer, got number 2.5"},
    {"degree_float_two", with(R"("degree": 2.0)"), "degree: expected an integer, got number 2.0"},
    {"degree_string", with(R"("degree": "2")"), "degree: expected an integer, got string \"2\""},
    {"degree_bool", with(R"("degree": true)"), "degree: expected an integer, got boolean true"},
    // material
    {"material_not_object", with(R"("material": [])"), "material: expected an object, got an array of 0 elements"},
    {"material_no_model", with(R"("material": {"young": 1})"), "material.model: is required"},
    {"material_model_unknown", with(R"("material": {"model": "mooney-rivlin"})"),
     R"(material.model: must be one of "linear", "corotational", "neo-hookean", got string "mooney-rivlin")"},
    {"material_young", material(R"("young": -5)"), "a.json: material.young: must be > 0, got -5"},
    {"material_young_null", material(R"("young": null)"), "material.young: expected a number, got null"},
    {"material_poisson_half", material(R"("poisson": 0.5)"), "material.poisson: must be in (-1, 0.5), got 0.5"},
    {"material_poisson_minus_one", material(R"("poisson": -1)"), "material.poisson: must be in (-1, 0.5), got -1"},
    {"material_density", material(R"("density": 0)"), "material.density: must be > 0, got 0"},
    {"material_corotation_linear", material(R"("corotation": "paper")"),
     "material.corotation: applies only to model 'corotational'"},
    {"material_corotation_name",
     with(R"("material": {"model": "corotational", "corotation": "exact"})"),
     R"(material.corotation: must be one of "consistent", "paper", got string "exact")"},
    {"integrator_projected_paper",
     with(R"("material": {"model": "corotational", "corotation": "paper"}, )"
          R"("integrator": {"method": "ida", "tangent": "projected"})"),
     "integrator.tangent: 'projected' needs material.model 'corotational' with corotation 'consistent'"},
    {"material_threshold", material(R"("inversion_threshold": 1)"),
     "material.inversion_threshold: must be in [0, 1), got 1"},
    {"material_threshold_negative", material(R"("inversion_threshold": -0.1)"),
     "material.inversion_threshold: must be in [0, 1), got -0.1"},
    {"material_unknown_key", material(R"("youngs": 1)"), "material.youngs: unknown key"},
    {"regions_not_array", material(R"("regions": {})"), "material.regions: expected an array, got an object"},
    {"region_not_object", material(R"("regions": [3])"), "material.regions[0]: expected an object, got number 3"},
    {"region_poisson", material(R"("regions": [{)" + kRegion + R"(}, {)" + kRegion + R"(, "poisson": 0.7}])"),
     "material.regions[1].poisson: must be in (-1, 0.5), got 0.7"},
    {"region_young", material(R"("regions": [{)" + kRegion + R"(, "young": 0}])"),
     "material.regions[0].young: must be > 0, got 0"},
    {"region_density", material(R"("regions": [{)" + kRegion + R"(, "density": -1}])"),
     "material.regions[0].density: must be > 0, got -1"},
    {"region_box_inverted", material(R"("regions": [{"box": {"min": [0, 2, 0], "max": [1, 1, 1]}}])"),
     "material.regions[0].box: min must be <= max componentwise, got min[1] = 2 > max[1] = 1"},
    {"region_unknown_key", material(R"("regions": [{)" + kRegion + R"(, "model": "linear"}])"),
     "material.regions[0].model: unknown key (expected one of box, elements, young, poisson, density)"},
    {"region_no_box", material(R"("regions": [{"young": 1}])"), "material.regions[0].box: is required"},
    // damping, gravity
    {"damping_mass", with(R"("damping": {"mass": -1})"), "damping.mass: must be >= 0, got -1"},
    {"damping_stiffness_type", with(R"("damping": {"stiffness": "a"})"),
     "damping.stiffness: expected a number, got string \"a\""},
    {"damping_unknown_key", with(R"("damping": {"alpha": 1})"), "damping.alpha: unknown key (expected one of mass, stiffness)"},
    {"gravity_length", with(R"("gravity": [0, 0, -9.81, 0])"),
     "gravity: expected an array of 3 numbers, got an array of 4 elements"},
    {"gravity_bool", with(R"("gravity": [0, false, 0])"), "gravity[1]: expected a number, got boolean false"},
    // fixed, loads
    {"fixed_not_array", with(R"("fixed": {"box": {}})"), "fixed: expected an array, got an object"},
    {"fixed_component_unknown",
     with(R"("fixed": [{)" + kRegion + R"(}, {)" + kRegion + R"(, "components": "xw"}])"),
     "a.json: fixed[1].components: unknown component 'w' (expected letters from \"xyz\")"},
    {"fixed_component_repeated", with(R"("fixed": [{)" + kRegion + R"(, "components": "xzx"}])"),
     "fixed[0].components: repeats component 'x'"},
    {"fixed_component_empty", with(R"("fixed": [{)" + kRegion + R"(, "components": ""}])"),
     "fixed[0].components: must not be empty"},
    {"fixed_component_upper", with(R"("fixed": [{)" + kRegion + R"(, "components": "X"}])"),
     "fixed[0].components: unknown component 'X'"},
    {"fixed_components_array", with(R"("fixed": [{)" + kRegion + R"(, "components": ["x"]}])"),
     "fixed[0].components: expected a string, got an array of 1 elements"},
    {"fixed_no_box", with(R"("fixed": [{"components": "x"}])"), "fixed[0].box: is required"},
    {"fixed_box_no_max", with(R"("fixed": [{"box": {"min": [0, 0, 0]}}])"), "fixed[0].box.max: is required"},
    {"fixed_box_inverted", with(R"("fixed": [{"box": {"min": [0, 0, 5], "max": [1, 1, 1]}}])"),
     "fixed[0].box: min must be <= max componentwise, got min[2] = 5 > max[2] = 1"},
    {"loads_force_length", with(R"("loads": [{)" + kRegion + R"(, "total_force": [0, 1]}])"),
     "loads[0].total_force: expected an array of 3 numbers"},
    {"loads_no_force", with(R"("loads": [{)" + kRegion + R"(}])"), "loads[0].total_force: is required"},
    {"loads_box_unknown_key", with(R"("loads": [{"box": {"center": [0, 0, 0]}, "total_force": [0, 0, 1]}])"),
     "loads[0].box.center: unknown key (expected one of min, max)"},
    // initial
    {"initial_velocity_angular_length", with(R"("initial": {"velocity": {"angular": [1, 2]}})"),
     "initial.velocity.angular: expected an array of 3 numbers"},
    {"initial_velocity_unknown_key", with(R"("initial": {"velocity": {"spin": [1, 2, 3]}})"),
     "initial.velocity.spin: unknown key (expected one of angular)"},
    {"initial_velocity_empty_object", with(R"("initial": {"velocity": {}})"), "initial.velocity.angular: is required"},
    {"initial_velocity_string", with(R"("initial": {"velocity": "fast"})"),
     "initial.velocity: expected an array of 3 numbers or {\"angular\": [3 numbers]}, got string \"fast\""},
    {"initial_scale_zero", with(R"("initial": {"scale": [1, 0, 1]})"), "initial.scale[1]: must be non-zero, got 0"},
    {"initial_unknown_key", with(R"("initial": {"position": [0, 0, 0]})"), "initial.position: unknown key"},
    // integrator
    {"integrator_no_method", with(R"("integrator": {"dt": 0.1})"), "integrator.method: is required"},
    {"integrator_method_unknown", integrator("rk4", R"("dt": 1)"),
     R"(integrator.method: must be one of "static", "implicit-euler", "ida", "arkode", "generalized-alpha", got string "rk4")"},
    {"integrator_rho_inf_above_one", integrator("generalized-alpha", R"("rho_inf": 1.5)"),
     "integrator.rho_inf: must be in [0, 1], got 1.5"},
    {"integrator_rho_inf_negative", integrator("generalized-alpha", R"("rho_inf": -0.1)"),
     "integrator.rho_inf: must be in [0, 1], got -0.1"},
    {"integrator_rho_inf_string", integrator("generalized-alpha", R"("rho_inf": "high")"),
     "integrator.rho_inf: expected a number"},
    {"integrator_rho_inf_with_euler", integrator("implicit-euler", R"("rho_inf": 0.5)"),
     "integrator.rho_inf: does not apply to method 'implicit-euler'"},
    {"integrator_newton_with_generalized_alpha", integrator("generalized-alpha", R"("newton": "full")"),
     "integrator.newton: does not apply to method 'generalized-alpha'"},
    {"integrator_full2n_with_generalized_alpha", integrator("generalized-alpha", R"("linear_solver": "full2n")"),
     "integrator.linear_solver: 'full2n' applies to methods 'ida' and 'arkode' only, not 'generalized-alpha'"},
    {"integrator_dt_with_ida", integrator("ida", R"("dt": 0.1)"), "integrator.dt: does not apply to method 'ida'"},
    {"integrator_linear_solver_name", integrator("arkode", R"("linear_solver": "lu")"),
     R"(integrator.linear_solver: must be one of "auto", "klu", "cholmod", "pcg", "full2n", got string "lu")"},
    {"integrator_preconditioner_name", integrator("ida", R"("linear_solver": "pcg", "preconditioner": "ilu")"),
     R"(integrator.preconditioner: must be one of "auto", "amg", "ic", "jacobi", got string "ilu")"},
    {"integrator_preconditioner_with_klu", integrator("implicit-euler", R"("linear_solver": "klu", "preconditioner": "ic")"),
     "integrator.preconditioner: applies to linear_solver 'pcg' and 'auto' only, not 'klu'"},
    {"integrator_preconditioner_with_cholmod",
     integrator("static", R"("linear_solver": "cholmod", "preconditioner": "amg")"),
     "integrator.preconditioner: applies to linear_solver 'pcg' and 'auto' only, not 'cholmod'"},
    {"integrator_full2n_with_euler", integrator("implicit-euler", R"("linear_solver": "full2n")"),
     "integrator.linear_solver: 'full2n' applies to methods 'ida' and 'arkode' only, not 'implicit-euler'; "
     "expected 'auto', 'klu', 'cholmod' or 'pcg'"},
    {"integrator_newton_matrix_with_ida", integrator("ida", R"("newton_matrix": "lagged")"),
     "integrator.newton_matrix: does not apply to method 'ida'"},
    {"integrator_newton_matrix_with_static", integrator("static", R"("newton_matrix": "lagged")"),
     "integrator.newton_matrix: does not apply to method 'static'"},
    {"integrator_newton_matrix_name", integrator("generalized-alpha", R"("newton_matrix": "chord")"),
     R"(integrator.newton_matrix: must be one of "every-iteration", "lagged", got string "chord")"},
    {"integrator_full2n_with_static", integrator("static", R"("linear_solver": "full2n")"),
     "integrator.linear_solver: 'full2n' applies to methods 'ida' and 'arkode' only, not 'static'"},
    {"integrator_rtol_with_static", integrator("static", R"("rtol": 1e-6)"),
     "integrator.rtol: does not apply to method 'static'"},
    {"integrator_table_with_euler", integrator("implicit-euler", R"("table": "X")"),
     "integrator.table: does not apply to method 'implicit-euler'"},
    {"integrator_max_order_with_arkode", integrator("arkode", R"("max_order": 3)"),
     "integrator.max_order: does not apply to method 'arkode'"},
    {"integrator_newton_with_ida", integrator("ida", R"("newton": "full")"),
     "integrator.newton: does not apply to method 'ida'"},
    {"integrator_unknown_key", integrator("ida", R"("order": 3)"), "integrator.order: unknown key (expected one of method"},
    {"integrator_dt_zero", integrator("implicit-euler", R"("dt": 0)"), "integrator.dt: must be > 0, got 0"},
    {"integrator_newton", integrator("implicit-euler", R"("newton": "quasi")"),
     R"(integrator.newton: must be one of "linearized", "full", got string "quasi")"},
    {"integrator_tol", integrator("static", R"("tol": 0)"), "integrator.tol: must be > 0, got 0"},
    {"integrator_step_cuts", integrator("implicit-euler", R"("max_step_cuts": 31)"),
     "integrator.max_step_cuts: must be an integer in [0, 30], got 31"},
    {"integrator_step_cuts_type", integrator("implicit-euler", R"("max_step_cuts": 2.5)"),
     "integrator.max_step_cuts: expected an integer"},
    {"integrator_step_cuts_with_ida", integrator("ida", R"("max_step_cuts": 2)"),
     "integrator.max_step_cuts: does not apply to method 'ida'"},
    {"integrator_fallback_type", integrator("implicit-euler", R"("fallback_step": "yes")"),
     "integrator.fallback_step: expected true or false, got string \"yes\""},
    {"integrator_fallback_with_static", integrator("static", R"("fallback_step": false)"),
     "integrator.fallback_step: does not apply to method 'static'"},
    {"integrator_iterations", integrator("static", R"("max_newton_iterations": 0)"),
     "integrator.max_newton_iterations: must be an integer >= 1, got 0"},
    {"integrator_load_steps_with_ida", integrator("ida", R"("load_steps": 4)"),
     "integrator.load_steps: does not apply to method 'ida'"},
    {"integrator_load_steps_with_euler", integrator("implicit-euler", R"("load_steps": 4)"),
     "integrator.load_steps: does not apply to method 'implicit-euler'"},
    {"integrator_load_steps_with_arkode", integrator("arkode", R"("load_steps": 4)"),
     "integrator.load_steps: does not apply to method 'arkode'"},
    {"integrator_load_steps_float", integrator("static", R"("load_steps": 2.5)"),
     "integrator.load_steps: expected an integer, got number 2.5"},
    {"integrator_load_steps_whole_float", integrator("static", R"("load_steps": 2.0)"),
     "integrator.load_steps: expected an integer, got number 2.0"},
    {"integrator_load_steps_string", integrator("static", R"("load_steps": "10")"),
     "integrator.load_steps: expected an integer, got string \"10\""},
    {"integrator_load_steps_zero", integrator("static", R"("load_steps": 0)"),
     "integrator.load_steps: must be an integer >= 1, got 0"},
    {"integrator_load_steps_negative", integrator("static", R"("load_steps": -3)"),
     "integrator.load_steps: must be an integer >= 1, got -3"},
    {"integrator_rtol", integrator("ida", R"("rtol": -1e-6)"), "integrator.rtol: must be > 0, got -1e-06"},
    {"integrator_atol", integrator("arkode", R"("atol": 0)"), "integrator.atol: must be > 0, got 0"},
    {"integrator_max_order", integrator("ida", R"("max_order": 6)"),
     "integrator.max_order: must be an integer in [1, 5], got 6"},
    {"integrator_max_order_zero", integrator("ida", R"("max_order": 0)"),
     "integrator.max_order: must be an integer in [1, 5], got 0"},
    {"integrator_table_empty", integrator("arkode", R"("table": "")"), "integrator.table: must not be empty"},
    {"integrator_max_step", integrator("arkode", R"("max_step": -1)"), "integrator.max_step: must be >= 0, got -1"},
    {"integrator_atol_velocity_zero", integrator("ida", R"("atol_velocity": 0)"),
     "integrator.atol_velocity: must be > 0, got 0"},
    {"integrator_atol_velocity_negative", integrator("arkode", R"("atol_velocity": -1e-3)"),
     "integrator.atol_velocity: must be > 0, got -0.001"},
    {"integrator_atol_velocity_string", integrator("ida", R"("atol_velocity": "1e-3")"),
     R"(integrator.atol_velocity: expected a number, got string "1e-3")"},
    {"integrator_atol_velocity_with_euler", integrator("implicit-euler", R"("atol_velocity": 1e-3)"),
     "integrator.atol_velocity: does not apply to method 'implicit-euler'"},
    {"integrator_atol_velocity_with_static", integrator("static", R"("atol_velocity": 1e-3)"),
     "integrator.atol_velocity: does not apply to method 'static'"},
    {"integrator_min_step_negative", integrator("ida", R"("min_step": -1)"),
     "integrator.min_step: must be >= 0, got -1"},
    {"integrator_min_step_above_max_step", integrator("arkode", R"("max_step": 1e-3, "min_step": 1e-2)"),
     "integrator.min_step: must be <= max_step (0.001), got 0.01"},
    {"integrator_min_step_with_euler", integrator("implicit-euler", R"("min_step": 1e-6)"),
     "integrator.min_step: does not apply to method 'implicit-euler'"},
    {"integrator_max_steps_zero", integrator("ida", R"("max_steps": 0)"),
     "integrator.max_steps: must be an integer >= 1, got 0"},
    {"integrator_max_steps_float", integrator("arkode", R"("max_steps": 1e6)"),
     "integrator.max_steps: expected an integer, got number 1000000.0"},
    {"integrator_max_steps_with_static", integrator("static", R"("max_steps": 10)"),
     "integrator.max_steps: does not apply to method 'static'"},
    {"integrator_budget_fixed_step", with(R"("integrator": {"method": "implicit-euler", "dt": 1e-4, "max_steps": 1000},
         "time": {"end": 1, "output_every": 0.5})"),
     "integrator.max_steps: time.end / dt = 1 / 0.0001 needs 10000 steps, more than the step budget of 1000; "
     "raise integrator.max_steps or integrator.dt"},
    {"integrator_budget_generalized_alpha", with(R"("integrator": {"method": "generalized-alpha", "dt": 0.01,
         "max_steps": 99}, "time": {"end": 1, "output_every": 0.5})"),
     "integrator.max_steps: time.end / dt = 1 / 0.01 needs 100 steps, more than the step budget of 99"},
    {"integrator_budget_max_step", with(R"("integrator": {"method": "arkode", "max_step": 1e-12},
         "time": {"end": 0.1, "output_every": 0.01})"),
     "integrator.max_steps: time.end / max_step = 0.1 / 1e-12 needs at least 100000000000 steps, more than the "
     "step budget of 1000000; raise integrator.max_steps or integrator.max_step"},
    {"integrator_tangent", integrator("static", R"("tangent": "secant")"),
     R"(integrator.tangent: must be one of "warped", "exact", "projected", got string "secant")"},
    // time
    {"time_end_zero", with(R"("time": {"end": 0})"), "time.end: must be > 0, got 0"},
    {"time_output_every_zero", with(R"("time": {"output_every": 0})"), "time.output_every: must be > 0, got 0"},
    {"time_output_every_after_end", with(R"("time": {"end": 1, "output_every": 2})"),
     "time.output_every: must be <= time.end (1), got 2"},
    {"time_unknown_key", with(R"("time": {"start": 0})"), "time.start: unknown key (expected one of end, output_every)"},
    // probes
    {"probe_name_empty", with(R"("probes": [{"name": "", "point": [0, 0, 0]}])"), "probes[0].name: must not be empty"},
    {"probe_name_missing", with(R"("probes": [{"point": [0, 0, 0]}])"), "probes[0].name: is required"},
    {"probe_point_missing", with(R"("probes": [{"name": "a"}])"), "probes[0].point: is required"},
    {"probe_name_duplicate",
     with(R"("probes": [{"name": "tip", "point": [0, 0, 0]}, {"name": "tip", "point": [1, 0, 0]}])"),
     "probes[1].name: duplicate probe name \"tip\""},
    {"probe_name_characters", with(R"("probes": [{"name": "a b", "point": [0, 0, 0]}])"),
     "probes[0].name: must contain only letters, digits, '_', '.', '-', got \"a b\""},
    {"probe_name_comma", with(R"("probes": [{"name": "a,b", "point": [0, 0, 0]}])"),
     "probes[0].name: must contain only letters"},
    {"probe_point_length", with(R"("probes": [{"name": "a", "point": [1, 0]}])"),
     "a.json: probes[0].point: expected an array of 3 numbers"},
    {"probes_not_array", with(R"("probes": "tip")"), "probes: expected an array, got string \"tip\""},
    // output
    {"output_vtu_string", with(R"("output": {"vtu": "yes"})"), "output.vtu: expected true or false, got string \"yes\""},
    {"unknown_key_with_newline", with(R"("out\nput": 1)"), R"(a.json: "out\nput": unknown key)"},
    {"output_unknown_key", with(R"("output": {"csv": true})"), "output.csv: unknown key (expected one of vtu)"},
};

INSTANTIATE_TEST_SUITE_P(Rules, MalformedScene, testing::ValuesIn(kMalformed),
                         [](const testing::TestParamInfo<Malformed>& info) { return info.param.name; });

TEST(Scene, CheckSupportedNamesWhatIsMissing) {
  EXPECT_EQ(support_error(R"({"mesh": {"file": "a.msh"}})"), "");
  EXPECT_EQ(support_error(R"({"mesh": {"surface": "a.off", "cell_size": 1}})"), "");
  EXPECT_EQ(support_error(with(R"("integrator": {"method": "ida"})")), "");
  EXPECT_EQ(support_error(with(R"("integrator": {"method": "arkode"})")), "");
  EXPECT_EQ(support_error(with(R"("integrator": {"method": "implicit-euler"}, "material": {"model": "corotational"},
                                 "damping": {"mass": 0.1}, "initial": {"scale": [1, 1, -1]})")),
            "");
  EXPECT_EQ(support_error(with(R"("material": {"model": "corotational"})")), "");  // load stepping and Newton
  // What only a dynamic run uses is refused by a static one, naming the key.
  EXPECT_EQ(support_error(with(R"("damping": {"mass": 0.1})")), "a.json: damping.mass: does not apply to method 'static'");
  EXPECT_EQ(support_error(with(R"("damping": {"stiffness": 0.1})")),
            "a.json: damping.stiffness: does not apply to method 'static'");
  EXPECT_EQ(support_error(with(R"("initial": {"velocity": [0, 0, 1]})")),
            "a.json: initial.velocity: does not apply to method 'static'");
  EXPECT_EQ(support_error(with(R"("initial": {"velocity": {"angular": [0, 0, 1]}})")),
            "a.json: initial.velocity: does not apply to method 'static'");
  EXPECT_EQ(support_error(with(R"("initial": {"scale": [1, 1, -1]})")),
            "a.json: initial.scale: does not apply to method 'static'");
  // A static run ignores time, and zero damping or a zero velocity is no damping or velocity.
  EXPECT_EQ(support_error(with(R"("time": {"end": 5}, "damping": {"mass": 0}, "initial": {"velocity": [0, 0, 0]})")),
            "");
  EXPECT_EQ(support_error(with(R"("initial": {"velocity": {"angular": [0, 0, 0]}, "scale": [1, 1, 1]})")), "");
}

}  // namespace
