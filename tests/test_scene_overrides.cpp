// --set overrides that a new user reaches for: `key=null` removes a key, and
// `integrator.method=M` switches the method, dropping the keys M does not
// take with a note naming them (the file itself stays strict). Also the
// scene side of element-set material regions (`material.regions[k].elements`,
// `mesh.materials`).
#include <bbfem/scene/scene.hpp>

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace {

using namespace bbfem;
using Method = IntegratorSpec::Method;

// The error of parsing `text` as "a.json" with the overrides, or "".
std::string parse_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scene(text, "a.json", "", overrides);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

const std::string kScene = R"({"mesh": {"box": {}}, "material": {"model": "linear", "young": 2e6},
  "integrator": {"method": "implicit-euler", "dt": 0.01, "newton": "full", "tol": 1e-9},
  "time": {"end": 2, "output_every": 0.5}})";

TEST(SceneOverrides, NullRemovesTheKeyAndTheDefaultsApply) {
  std::vector<std::string> notes;
  const Scene s = parse_scene(kScene, "a.json", "", {"time=null", "material.young=null"}, &notes);
  EXPECT_EQ(s.time.end, TimeSpec{}.end);
  EXPECT_EQ(s.time.output_every, TimeSpec{}.output_every);
  EXPECT_EQ(s.material.young, MaterialSpec{}.young);
  EXPECT_EQ(s.integrator.dt, 0.01);  // the rest untouched
  EXPECT_TRUE(notes.empty());
  // Removing a required key gives the file's own "is required" error.
  EXPECT_EQ(parse_error(kScene, {"mesh=null"}), "a.json: mesh: is required");
  EXPECT_EQ(parse_error(kScene, {"integrator.method=null"}), "a.json: integrator.method: is required");
}

TEST(SceneOverrides, NullRemovesAnArrayElement) {
  const std::string text = R"({"mesh": {"box": {}}, "probes": [{"name": "a", "point": [0, 0, 0]},
    {"name": "b", "point": [1, 0, 0]}]})";
  const Scene s = parse_scene(text, "a.json", "", {"probes[0]=null"});
  ASSERT_EQ(s.probes.size(), 1u);
  EXPECT_EQ(s.probes[0].name, "b");
}

TEST(SceneOverrides, RemovingAMissingKeyChangesNothingAndSaysSo) {
  std::vector<std::string> notes;
  const Scene s = parse_scene(kScene, "a.json", "", {"gravity=null", "damping.mass=null", "probes[3]=null"}, &notes);
  EXPECT_EQ(s.gravity, Eigen::Vector3d::Zero());
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0], "--set gravity=null: a.json has no gravity (nothing removed)");
  EXPECT_EQ(notes[1], "--set damping.mass=null: a.json has no damping (nothing removed)");
  EXPECT_EQ(notes[2], "--set probes[3]=null: a.json has no probes (nothing removed)");
  // Walking through a value that is no object is still an error.
  EXPECT_EQ(parse_error(kScene, {"time.end.x=null"}), "--set 'time.end.x=null': time.end is not an object");
}

TEST(SceneOverrides, NullIsNamedOnceInMessages) {
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "time": null})"), "a.json: time: expected an object, got null");
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "gravity": [0, null, 0]})"),
            "a.json: gravity[1]: expected a number, got null");
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "probes": [{"name": null, "point": [0, 0, 0]}]})"),
            "a.json: probes[0].name: expected a string, got null");
  // The other types keep their type word, shown once.
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "time": 3})"), "a.json: time: expected an object, got number 3");
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "time": "x"})"),
            "a.json: time: expected an object, got string \"x\"");
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "time": false})"),
            "a.json: time: expected an object, got boolean false");
}

// A switch from implicit-euler (dt, newton, tol) to each other method.
struct Switch {
  const char* method;
  Method expected;
  std::string note;  // "" when nothing is dropped
};

class SceneMethodSwitch : public testing::TestWithParam<Switch> {};

TEST_P(SceneMethodSwitch, DropsTheKeysTheNewMethodDoesNotTake) {
  const Switch& c = GetParam();
  std::vector<std::string> notes;
  const Scene s = parse_scene(kScene, "a.json", "", {std::string("integrator.method=") + c.method}, &notes);
  EXPECT_EQ(s.integrator.method, c.expected);
  if (c.note.empty()) {
    EXPECT_TRUE(notes.empty());
  } else {
    ASSERT_EQ(notes.size(), 1u);
    EXPECT_EQ(notes[0], c.note);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Methods, SceneMethodSwitch,
    testing::Values(
        Switch{"ida", Method::ida,
               "--set integrator.method=ida drops integrator.dt, integrator.newton, integrator.tol (not ida keys)"},
        Switch{"arkode", Method::arkode,
               "--set integrator.method=arkode drops integrator.dt, integrator.newton, integrator.tol (not arkode "
               "keys)"},
        Switch{"generalized-alpha", Method::generalized_alpha,
               "--set integrator.method=generalized-alpha drops integrator.newton (not generalized-alpha keys)"},
        Switch{"static", Method::static_solve,
               "--set integrator.method=static drops integrator.dt, integrator.newton (not static keys)"},
        Switch{"implicit-euler", Method::implicit_euler, ""}),
    [](const testing::TestParamInfo<Switch>& info) {
      std::string name = info.param.method;
      for (char& ch : name)
        if (ch == '-') ch = '_';
      return name;
    });

TEST(SceneOverrides, SwitchKeepsTheValuesTheNewMethodTakes) {
  const Scene s = parse_scene(kScene, "a.json", "", {"integrator.method=generalized-alpha"});
  EXPECT_EQ(s.integrator.dt, 0.01);
  EXPECT_EQ(s.integrator.tol, 1e-9);
}

TEST(SceneOverrides, SwitchFromIdaToImplicitEuler) {
  const std::string text = R"({"mesh": {"box": {}}, "integrator": {"method": "ida", "rtol": 1e-7, "atol": 1e-10,
    "max_order": 3, "max_steps": 5000}})";
  std::vector<std::string> notes;
  const Scene s = parse_scene(text, "a.json", "", {"integrator.method=implicit-euler", "integrator.dt=1e-3"}, &notes);
  EXPECT_EQ(s.integrator.method, Method::implicit_euler);
  EXPECT_EQ(s.integrator.dt, 1e-3);
  EXPECT_EQ(s.integrator.max_steps, 5000);  // implicit-euler takes max_steps
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0],
            "--set integrator.method=implicit-euler drops integrator.atol, integrator.max_order, integrator.rtol "
            "(not implicit-euler keys)");
}

TEST(SceneOverrides, WithoutASwitchMixedKeysStayErrors) {
  // In the file itself.
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "integrator": {"method": "ida", "dt": 0.01}})"),
            "a.json: integrator.dt: does not apply to method 'ida'");
  // The same method given again is no switch.
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "integrator": {"method": "ida", "dt": 0.01}})",
                        {"integrator.method=ida"}),
            "a.json: integrator.dt: does not apply to method 'ida'");
  // A key set by an override is the user's request, never dropped.
  EXPECT_EQ(parse_error(kScene, {"integrator.method=ida", "integrator.dt=0.001"}),
            "a.json: integrator.dt: does not apply to method 'ida'");
  // A key of another method set on its own.
  EXPECT_EQ(parse_error(kScene, {"integrator.rtol=1e-6"}),
            "a.json: integrator.rtol: does not apply to method 'implicit-euler'");
  // A whole integrator block given by --set is taken as written.
  EXPECT_EQ(parse_error(kScene, {R"(integrator={"method": "ida", "dt": 0.1})"}),
            "a.json: integrator.dt: does not apply to method 'ida'");
  // An unknown method is reported as such, with nothing dropped.
  EXPECT_EQ(parse_error(kScene, {"integrator.method=rk4"}).rfind("a.json: integrator.method: must be one of", 0), 0u);
}

// material.regions[k].elements and mesh.materials: the scene side (the
// mesh side is in test_veg.cpp).
TEST(SceneElementRegions, ElementsBySetNameOrIndex) {
  const Scene s = parse_scene(R"({"mesh": {"file": "bar.veg", "materials": "file"}, "material": {"model": "linear",
    "regions": [{"elements": "soft", "young": 1e5}, {"elements": [0, 3, 7], "density": 10},
                {"box": {"min": [0, 0, 0], "max": [1, 1, 1]}, "poisson": 0.2}]}})",
                              "a.json", "");
  EXPECT_EQ(s.mesh.materials, MeshSpec::Materials::file);
  ASSERT_EQ(s.material.regions.size(), 3u);
  EXPECT_EQ(s.material.regions[0].element_set, "soft");
  EXPECT_FALSE(s.material.regions[0].elements.has_value());
  EXPECT_EQ(s.material.regions[0].young, 1e5);
  ASSERT_TRUE(s.material.regions[1].elements.has_value());
  EXPECT_EQ(*s.material.regions[1].elements, (std::vector<int>{0, 3, 7}));
  EXPECT_FALSE(s.material.regions[2].elements.has_value());
  EXPECT_EQ(s.material.regions[2].box.max, Eigen::Vector3d(1, 1, 1));
  // The default leaves the file's materials unused.
  EXPECT_EQ(parse_scene(R"({"mesh": {"file": "bar.VEG"}})", "a.json", "").mesh.materials, MeshSpec::Materials::scene);
}

TEST(SceneElementRegions, ErrorsNameTheKey) {
  EXPECT_EQ(parse_error(R"({"mesh": {"box": {}}, "material": {"model": "linear",
    "regions": [{"elements": "soft", "young": 1e5}]}})"),
            "a.json: material.regions[0].elements: an element set by name needs a .veg mesh file; give 0-based "
            "element indices instead");
  EXPECT_EQ(parse_error(R"({"mesh": {"file": "bar.veg"}, "material": {"model": "linear",
    "regions": [{"elements": [0, -1]}]}})"),
            "a.json: material.regions[0].elements[1]: must be an integer >= 0, got -1");
  EXPECT_EQ(parse_error(R"({"mesh": {"file": "bar.veg"}, "material": {"model": "linear",
    "regions": [{"elements": 3}]}})"),
            "a.json: material.regions[0].elements: expected a set name or an array of element indices, got number 3");
  EXPECT_EQ(parse_error(R"({"mesh": {"file": "bar.veg"}, "material": {"model": "linear",
    "regions": [{"elements": [0], "box": {"min": [0, 0, 0], "max": [1, 1, 1]}}]}})"),
            "a.json: material.regions[0].elements: a region has either \"box\" or \"elements\", not both");
  EXPECT_EQ(parse_error(R"({"mesh": {"file": "bar.msh", "materials": "file"}})"),
            "a.json: mesh.materials: applies only to a .veg mesh file (\"file\": \"x.veg\")");
  EXPECT_EQ(parse_error(R"({"mesh": {"file": "bar.veg", "materials": "vega"}})"),
            "a.json: mesh.materials: must be one of \"scene\", \"file\", got string \"vega\"");
}

}  // namespace
