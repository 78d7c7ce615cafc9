// Scene reading and validation (core/params, core/scene, core/material): every kind of bad
// input is an InputError naming the key path (and line), defaults are filled in, --set works.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <charconv>
#include <cmath>
#include <functional>

#include "core/errors.hpp"
#include "core/scene.hpp"

using namespace fctlab;

namespace {

const char* kGood = R"(scene: t
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: flyer,  material: steel, from: -0.02, to: 0.0, velocity: 50}
  - {name: target, material: steel, from: 0.0,   to: 0.10}
output:
  times: [10e-6, 28e-6]
method:
  spacing: 1.25e-4
)";

SceneFile read(const std::string& text, const std::vector<std::string>& sets = {}) {
  return read_scene(load_scene_string(text, "test.yaml", sets));
}

/// The message of the InputError that reading `text` throws ("" if none is thrown).
std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    SceneFile f = read(text, sets);
    f.root.finish();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  EXPECT_NE(p, std::string::npos) << from;
  return s.replace(p, from.size(), to);
}

}  // namespace

TEST(Scene, DefaultsAreFilledIn) {
  SceneFile f = read(kGood);
  const Scene& s = f.scene;
  EXPECT_EQ(s.name, "t");
  ASSERT_EQ(s.bodies.size(), 2u);
  EXPECT_DOUBLE_EQ(s.bodies[1].velocity, 0.0);
  EXPECT_EQ(s.left.kind, Boundary::Kind::free);
  EXPECT_EQ(s.interfaces, InterfaceKind::separable);
  EXPECT_DOUBLE_EQ(s.end_time, 28e-6);  // defaults to the last output time
  EXPECT_EQ(s.method.discretisation, "sph");
  EXPECT_EQ(s.method.integrator.name, "leapfrog");
  EXPECT_DOUBLE_EQ(s.method.integrator.cfl, 0.5);
  EXPECT_FALSE(s.method.stabilisation.viscosity || s.method.stabilisation.fct);
  // Uniaxial-strain wave speed sqrt((K + 4G/3)/rho) = 6565.6 m/s (DESIGN.md, Facts).
  EXPECT_NEAR(s.material_of(s.bodies[0]).wave_speed(), 6565.58, 0.01);
  const std::string y = f.resolved_yaml();
  EXPECT_NE(y.find("end_time: 2.8e-05"), std::string::npos) << y;
  EXPECT_NE(y.find("cfl: 0.5"), std::string::npos) << y;
}

TEST(Scene, ResolvedSceneReadsBackToTheSameScene) {
  SceneFile f = read(kGood);
  SceneFile g = read(f.resolved_yaml());
  EXPECT_EQ(f.resolved_yaml(), g.resolved_yaml());
  EXPECT_EQ(g.scene.bodies[0].velocity, 50.0);
  EXPECT_EQ(g.scene.method.spacing, 1.25e-4);
}

// resolved.yaml's numbers in a form that YAML 1.1 readers take as numbers too: PyYAML's
// safe_load read "4e-06" and "-1e-04" (no decimal point) as strings, "2.5e-06" as a number,
// so a user's script got a list of mixed types (outside sweep 6). Every scalar that is a
// number with an exponent has a decimal point, and reads back to the same value.
TEST(Scene, ResolvedNumbersWithAnExponentHaveADecimalPoint) {
  SceneFile f = read(kGood, {"output.times=[2.5e-6, 4e-6, 1e-5]", "bodies.0.velocity=1e-4",
                             "method.spacing=1e-4"});
  const std::string y = f.resolved_yaml();
  EXPECT_NE(y.find("[2.5e-06, 4.0e-06, 1.0e-05]"), std::string::npos) << y;
  long exponents = 0;
  std::function<void(const YAML::Node&)> walk = [&](const YAML::Node& n) {
    if (n.IsMap()) {
      for (const auto& kv : n) walk(kv.second);
    } else if (n.IsSequence()) {
      for (const auto& x : n) walk(x);
    } else if (n.IsScalar()) {
      const std::string& t = n.Scalar();
      double v = 0;
      const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
      if (r.ec == std::errc() && r.ptr == t.data() + t.size() &&
          t.find_first_of("eE") != std::string::npos) {
        ++exponents;
        EXPECT_NE(t.find('.'), std::string::npos) << t;
      }
    }
  };
  walk(YAML::Load(y));
  EXPECT_GE(exponents, 5);  // the times, the velocity, the spacing
  SceneFile g = read(y);
  EXPECT_EQ(g.scene.output_times, (std::vector<double>{2.5e-6, 4e-6, 1e-5}));
  EXPECT_EQ(g.scene.bodies[0].velocity, 1e-4);
  EXPECT_EQ(g.scene.method.spacing, 1e-4);
}

TEST(Scene, OverridesByDottedPath) {
  SceneFile f = read(kGood, {"bodies.0.velocity=80", "method.integrator.name=ssprk3",
                             "method.stabilisation=[viscosity, fct]", "boundaries.right=fixed"});
  EXPECT_DOUBLE_EQ(f.scene.bodies[0].velocity, 80.0);
  EXPECT_EQ(f.scene.method.integrator.name, "ssprk3");
  EXPECT_TRUE(f.scene.method.stabilisation.viscosity);
  EXPECT_TRUE(f.scene.method.stabilisation.fct);
  EXPECT_EQ(f.scene.right.kind, Boundary::Kind::fixed);
  SceneFile g = read(kGood, {"boundaries.left={velocity: -3}"});
  EXPECT_EQ(g.scene.left.kind, Boundary::Kind::velocity);
  EXPECT_DOUBLE_EQ(g.scene.left.prescribed_velocity(), -3.0);
}

TEST(Scene, BadOverridesAreInputErrors) {
  EXPECT_NE(error_of(kGood, {"novalue"}).find("PATH=VALUE"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"bodies.7.velocity=1"}).find("not an index"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"bodies.0.velocity=fast"}).find("bodies.0.velocity"), std::string::npos);
  EXPECT_NE(error_of(kGood, {"bodies.0.velocity=fast"}).find("(--set)"), std::string::npos);
  // A key inside a block given whole on the command line is the command line's too: its line
  // is the value's own, and had been reported as the scene file's line 1 (an outside sweep).
  for (const std::string& set : {std::string("bodies.0={name: x, material: steel, from: -0.02, "
                                             "to: 0, colour: red}"),
                                 std::string("bodies.0=5"), std::string("bodies=[5]")}) {
    const std::string e = error_of(kGood, {set});
    EXPECT_NE(e.find("test.yaml (--set): bodies.0"), std::string::npos) << set << ": " << e;
  }
}

struct BadCase {
  const char* what;
  std::string text;
  const char* must_mention;
};

TEST(Scene, EveryKindOfBadSceneNamesTheKey) {
  const std::string g = kGood;
  const std::vector<BadCase> cases = {
      {"empty", "", "empty"},
      {"binary", std::string("scene: a\n\x01\x02\x03", 12), "binary"},
      {"syntax", "materials: {\n", "YAML syntax error"},
      {"truncated", g.substr(0, g.size() / 2), "test.yaml"},
      {"top-level list", "- 1\n- 2\n", "mapping"},
      {"unknown top key", g + "colour: red\n", "colour"},
      {"unknown nested key",
       replace(g, "velocity: 50}", "velocity: 50, speed: 3}"), "bodies.0.speed"},
      {"missing spacing", replace(g, "  spacing: 1.25e-4\n", ""), "method.spacing"},
      {"wrong type", replace(g, "velocity: 50", "velocity: fast"), "bodies.0.velocity"},
      {"list for number", replace(g, "velocity: 50", "velocity: [1, 2]"), "bodies.0.velocity"},
      {"negative density", replace(g, "density: 7800", "density: -1"), "materials.steel.density"},
      {"unknown model", replace(g, "model: linear_elastic", "model: jelly"), "linear_elastic"},
      {"unknown material", replace(g, "material: steel, from: 0.0", "material: lead, from: 0.0"),
       "bodies.1.material"},
      {"overlap", replace(g, "from: 0.0,   to", "from: -0.01,   to"), "starts at -0.01 inside body"},
      // (it read "starts at -0.1 inside body 'flyer'", which it does not touch: a sweep, 2026-12-18)
      {"out of order", replace(g, "from: 0.0,   to: 0.10", "from: -0.1,   to: -0.05"),
       "body 'target' lies left of body 'flyer' (-0.02 .. 0), which the list puts before it"},
      {"zero length", replace(g, "to: 0.10", "to: 0.0"), "positive length"},
      {"spacing too coarse", replace(g, "spacing: 1.25e-4", "spacing: 0.01"), "fewer than 4"},
      {"spacing too fine for memory", replace(g, "spacing: 1.25e-4", "spacing: 1e-15"), "memory"},
      {"non-increasing times", replace(g, "[10e-6, 28e-6]", "[28e-6, 10e-6]"), "increasing"},
      {"negative time", replace(g, "[10e-6, 28e-6]", "[-1e-6, 28e-6]"), ">= 0"},
      {"only time 0, no end_time", replace(g, "[10e-6, 28e-6]", "[0]"), "must be > 0"},
      {"time after end", g + "end_time: 20e-6\n", "after end_time"},
      {"bad boundary", g + "boundaries: {left: sticky}\n", "boundaries.left"},
      {"bad stabilisation", replace(g, "  spacing", "  stabilisation: magic\n  spacing"),
       "method.stabilisation"},
      {"bad interface", g + "interfaces: glued\n", "separable, bonded"},
      {"bonded with gap", replace(g, "from: 0.0,   to", "from: 0.01,   to") + "interfaces: bonded\n",
       "must touch"},
      {"cfl out of range", replace(g, "  spacing", "  integrator: {cfl: -1}\n  spacing"),
       "method.integrator.cfl"},
      {"infinite value", replace(g, "velocity: 50", "velocity: .inf"), "finite"},
  };
  for (const auto& c : cases) {
    const std::string msg = error_of(c.text);
    EXPECT_FALSE(msg.empty()) << c.what << ": no error";
    EXPECT_NE(msg.find(c.must_mention), std::string::npos) << c.what << ": " << msg;
    EXPECT_NE(msg.find("test.yaml"), std::string::npos) << c.what << ": " << msg;
  }
}

// Output time 0 is the initial state; the 4-point minimum of a body allows for the round-off
// of coordinates far from the origin (1000.0004 - 1000.0 is 3.9999999 spacings of 1e-4).
TEST(Scene, TimeZeroAndBodiesFarFromTheOriginAreValid) {
  const std::string g = kGood;
  EXPECT_EQ(error_of(replace(g, "[10e-6, 28e-6]", "[0, 10e-6]")), "");
  EXPECT_EQ(error_of(replace(g, "[10e-6, 28e-6]", "[0]") + "end_time: 1e-6\n"), "");
  std::string far = replace(g, "from: -0.02, to: 0.0,", "from: 999.9996, to: 1000.0,");
  far = replace(far, "from: 0.0,   to: 0.10", "from: 1000.0,   to: 1000.0004");
  far = replace(far, "spacing: 1.25e-4", "spacing: 1e-4");
  EXPECT_EQ(error_of(far), "");
}

TEST(Scene, ErrorsCarryTheLineNumber) {
  const std::string msg = error_of(replace(kGood, "velocity: 50", "velocity: fast"));
  EXPECT_NE(msg.find("test.yaml:5:"), std::string::npos) << msg;  // bodies.0 is on line 5
  // A single output time given as a scalar (its line was lost when the list was formed).
  const std::string one = error_of(replace(kGood, "times: [10e-6, 28e-6]", "times: soon"));
  EXPECT_NE(one.find("test.yaml:8: output.times"), std::string::npos) << one;
}

TEST(Scene, RepeatedKeysAreRefusedWithTheirLine) {
  // yaml-cpp keeps both entries of a repeated key and reads the first; YAML allows one.
  std::string msg = error_of(replace(kGood, "velocity: 50", "velocity: 50, velocity: -50"));
  EXPECT_NE(msg.find("test.yaml:5: bodies.0.velocity"), std::string::npos) << msg;
  EXPECT_NE(msg.find("twice"), std::string::npos) << msg;
  msg = error_of(replace(kGood, "density: 7800,", "density: 7800, density: 78000,"));
  EXPECT_NE(msg.find("test.yaml:3: materials.steel.density"), std::string::npos) << msg;
  msg = error_of(std::string(kGood) + "method:\n  spacing: 1e-3\n");
  EXPECT_NE(msg.find("test.yaml:11: method"), std::string::npos) << msg;  // the repeat
  EXPECT_EQ(error_of(kGood), "");
}

TEST(Scene, AliasesWorkButCyclesAndExpansionBombsAreRefused) {
  // An alias to a whole block reads as the block (the same scene as writing it out).
  const std::string aliased =
      replace(replace(kGood, "steel: {", "steel: &st {"), "bodies:", "  steel2: *st\nbodies:");
  const SceneFile f = read(replace(aliased, "steel, from: 0.0", "steel2, from: 0.0"));
  EXPECT_EQ(f.scene.materials[f.scene.bodies[1].material].name, "steel2");
  EXPECT_EQ(f.scene.material_of(f.scene.bodies[1]).density(), 7800.0);
  // An alias to a block that contains it recursed until the stack overflowed (a segmentation
  // fault); now an InputError with its line, in a map and in a list.
  std::string msg = error_of(std::string(kGood) + "extra: &a {b: *a}\n");
  EXPECT_NE(msg.find("test.yaml:11: extra.b: an alias refers to a block that contains it"),
            std::string::npos)
      << msg;
  msg = error_of(std::string(kGood) + "extra: &a [1, *a]\n");
  EXPECT_NE(msg.find("extra.1: an alias refers to a block that contains it"), std::string::npos)
      << msg;
  // Ten levels of ten aliases each expand to 1e10 blocks: the walk took exponential time.
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int k = 1; k <= 10; ++k) {
    bomb += "a" + std::to_string(k) + ": &a" + std::to_string(k) + " [";
    for (int j = 0; j < 10; ++j) bomb += (j ? ", *a" : "*a") + std::to_string(k - 1);
    bomb += "]\n";
  }
  msg = error_of(std::string(kGood) + bomb);
  EXPECT_NE(msg.find("more than 100000 blocks once its aliases are expanded"), std::string::npos)
      << msg;
}

TEST(Scene, MergeKeysAndSecondDocumentsAreRefused) {
  // yaml-cpp reads `<<` as an ordinary key: the block then lacked the merged keys.
  std::string msg = error_of(replace(replace(kGood, "steel: {", "steel: &st {"), "bodies:",
                                     "  soft: {<<: *st, density: 780}\nbodies:"));
  EXPECT_NE(msg.find("test.yaml:4: materials.soft.<<: a YAML merge key"), std::string::npos)
      << msg;
  // A second document was ignored without a word.
  msg = error_of(std::string(kGood) + "---\nscene: other\n");
  EXPECT_NE(msg.find("test.yaml:12: a second YAML document"), std::string::npos) << msg;
  EXPECT_EQ(error_of(std::string("---\n") + kGood + "...\n"), "");  // one document, marked
}

TEST(Scene, UnknownTagsAndKeysThatAreNoNamesAreRefused) {
  // yaml-cpp keeps a tag and reads the value as if it were not there: `!foo 7800` ran as 7800
  // (a sweep of unseen scenes, 2026-12-18). YAML's core tags state a type and stay valid.
  std::string msg = error_of(replace(kGood, "density: 7800", "density: !foo 7800"));
  EXPECT_NE(msg.find("test.yaml:3: materials.steel.density: a YAML tag ('!foo')"),
            std::string::npos)
      << msg;
  msg = error_of(replace(kGood, "bodies:", "bodies: !!binary"));
  EXPECT_NE(msg.find("test.yaml:4: bodies: a YAML tag ('!!binary')"), std::string::npos) << msg;
  msg = error_of(replace(kGood, "steel: {", "!key steel: {"));
  EXPECT_NE(msg.find("test.yaml:3: materials.steel: a YAML tag ('!key')"), std::string::npos)
      << msg;
  msg = error_of(kGood, {"method.spacing=!foo 1e-4"});
  EXPECT_NE(msg.find("--set 'method.spacing=!foo 1e-4': method.spacing: a YAML tag ('!foo')"),
            std::string::npos)
      << msg;
  EXPECT_EQ(error_of(replace(kGood, "spacing: 1.25e-4", "spacing: !!float 1.25e-4")), "");
  EXPECT_EQ(error_of(replace(kGood, "bodies:", "bodies: !!seq")), "");
  // A key `~` (null), or a list or mapping as a key, was reported without its line or path.
  msg = error_of(replace(kGood, "method:\n", "method:\n  ~: 3\n"));
  EXPECT_NE(msg.find("test.yaml:10: method: a key that is null (~); expected a name"),
            std::string::npos)
      << msg;
  msg = error_of(std::string(kGood) + "[a, b]: 1\n");
  EXPECT_NE(msg.find("test.yaml:11: (top level): a key that is a list; expected a name"),
            std::string::npos)
      << msg;
  // Inside a --set value, repeated keys are refused as in the file.
  msg = error_of(kGood, {"method.fct={limiter: widened, limiter: zalesak}"});
  EXPECT_NE(msg.find("method.fct.limiter: the key appears twice in its block"), std::string::npos)
      << msg;
}

// The short forms the README documents: one output time as a number, `[]` for none (the end
// time alone; stabilisation none), a list of one stabilisation as its name.
TEST(Scene, ShortFormsOfTimesAndStabilisationReadAsDocumented) {
  Scene s = read(kGood, {"output.times=5e-6", "end_time=8e-6"}).scene;
  EXPECT_EQ(s.output_times, std::vector<double>{5e-6});
  EXPECT_EQ(s.end_time, 8e-6);
  s = read(kGood, {"output.times=[]", "end_time=8e-6"}).scene;
  EXPECT_EQ(s.output_times, std::vector<double>{8e-6});
  EXPECT_NE(error_of(kGood, {"output.times=[]"}).find("give output.times or end_time"),
            std::string::npos);
  s = read(kGood, {"method.stabilisation=[fct]"}).scene;
  EXPECT_TRUE(s.method.stabilisation.fct);
  EXPECT_FALSE(s.method.stabilisation.viscosity);
  s = read(kGood, {"method.stabilisation=[]"}).scene;
  EXPECT_EQ(s.method.stabilisation.text(), "none");
  EXPECT_NE(error_of(kGood, {"output.times={a: 1}"}).find("expected a list of times"),
            std::string::npos);
}

// Finite values whose wave speed or impedance is not: the run stopped at step 0 with status 3
// ("step size collapse", a stable step of 0 or inf), the message naming no key (a sweep of
// unseen scenes, 2026-12-18).
TEST(Scene, MaterialsWhoseWaveSpeedIsOutOfRangeAreRefused) {
  const std::string steel =
      "steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}";
  for (const auto& [bad, shown] : std::vector<std::pair<std::string, std::string>>{
           {"steel: {model: linear_elastic, density: 7800, bulk_modulus: 1.7e308, "
            "shear_modulus: 1.7e308}",
            "K + 4G/3 = inf Pa"},
           {"steel: {model: linear_elastic, density: 1e-300, bulk_modulus: 222.5e9, "
            "shear_modulus: 85.3e9}",
            "wave speed sqrt((K + 4G/3) / density) = inf m/s"},
           {"steel: {model: linear_elastic, density: 1e308, bulk_modulus: 1e-300, "
            "shear_modulus: 0}",
            "wave speed sqrt((K + 4G/3) / density) = 0 m/s"}}) {
    const std::string msg = error_of(replace(kGood, steel, bad));
    EXPECT_NE(msg.find("test.yaml:3: materials.steel: K + 4G/3 ="), std::string::npos) << msg;
    EXPECT_NE(msg.find(shown), std::string::npos) << msg;
  }
  // Far from the usual, but representable: accepted.
  EXPECT_EQ(error_of(replace(kGood, steel,
                             "steel: {model: linear_elastic, density: 1e-20, bulk_modulus: 1e-10, "
                             "shear_modulus: 0}")),
            "");
}

// An empty scene's message names what a scene needs, and no more: a scene of materials,
// bodies, an end time and a spacing is complete (it had named 'output' as required and not
// the spacing; outside sweep 10).
TEST(Scene, AnEmptySceneNamesWhatASceneNeeds) {
  const std::string m = error_of("");
  EXPECT_NE(m.find("the scene is empty; expected a mapping with at least 'materials', 'bodies', "
                   "'end_time' or 'output.times', and 'method.spacing'"),
            std::string::npos)
      << m;
  EXPECT_EQ(error_of("materials: {steel: {model: linear_elastic, density: 7800, bulk_modulus: "
                     "222.5e9, shear_modulus: 85.3e9}}\nbodies: [{name: a, material: steel, "
                     "from: 0, to: 0.01}]\nend_time: 1e-6\nmethod: {spacing: 1e-3}\n"),
            "");
}

TEST(Scene, ADirectoryGivenAsTheSceneIsNamedAsOne) {
  // It read as an empty file ("the scene is empty").
  try {
    load_scene_file(::testing::TempDir(), {});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory; expected a YAML scene file"),
              std::string::npos)
        << e.what();
  }
}

TEST(Scene, QuotedNumbersAndRepeatedStabilisationsAreRefused) {
  // yaml-cpp converts the text "7800" to a number; in YAML it is text (a wrong type).
  for (const std::string q : {"\"7800\"", "'7800'", "!!str 7800"}) {
    const std::string msg = error_of(replace(kGood, "density: 7800", "density: " + q));
    EXPECT_NE(msg.find("test.yaml:3: materials.steel.density: expected a number, got the text"),
              std::string::npos)
        << msg;
  }
  EXPECT_EQ(error_of(replace(kGood, "density: 7800", "density: !!float 7800")), "");
  EXPECT_NE(error_of(kGood, {"bodies.0.velocity='50'"}).find("expected a number"),
            std::string::npos);
  // [viscosity, viscosity] read as viscosity; the order of two different ones is free.
  EXPECT_NE(error_of(kGood, {"method.stabilisation=[viscosity, viscosity]"})
                .find("method.stabilisation: 'viscosity' is listed twice"),
            std::string::npos);
  EXPECT_EQ(error_of(kGood, {"method.stabilisation=[fct, viscosity]"}), "");
}

TEST(Scene, AMissingKeyNamesItsLikelyMisspelling) {
  // `methd:` read as a missing method block ("method.spacing: missing required key").
  std::string msg = error_of(replace(kGood, "method:", "methd:"));
  EXPECT_NE(msg.find("method.spacing: missing required key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("the block has 'methd' (line 9), a misspelling of 'method'?"),
            std::string::npos)
      << msg;
  msg = error_of(replace(kGood, "bodies:", "bodys:"));
  EXPECT_NE(msg.find("'bodys' (line 4), a misspelling of 'bodies'?"), std::string::npos) << msg;
  msg = error_of(replace(kGood, "spacing:", "spacng:"));
  EXPECT_NE(msg.find("'spacng' (line 10), a misspelling of 'spacing'?"), std::string::npos)
      << msg;
  // Nothing alike: no hint.
  msg = error_of(replace(kGood, "spacing: 1.25e-4", "resolution: 1.25e-4"));
  EXPECT_NE(msg.find("method.spacing: missing required key"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("misspelling"), std::string::npos) << msg;
}

TEST(Scene, UnknownKeyListsTheAllowedOnes) {
  const std::string msg = error_of(replace(kGood, "velocity: 50}", "velocity: 50, speed: 3}"));
  EXPECT_NE(msg.find("allowed here"), std::string::npos) << msg;
  EXPECT_NE(msg.find("velocity"), std::string::npos) << msg;
}

TEST(Scene, MessagesCanNameMissingKeysOfBlocksAddedByOverrides) {
  SceneFile f = read(kGood, {"method.integrator.cfl=0.3"});
  EXPECT_DOUBLE_EQ(f.scene.method.integrator.cfl, 0.3);
  const std::string w = f.integrator.where("name");  // a key the block does not have
  EXPECT_NE(w.find("method.integrator.name"), std::string::npos) << w;
  EXPECT_NE(w.find("test.yaml"), std::string::npos) << w;
}
