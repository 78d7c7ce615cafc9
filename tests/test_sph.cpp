// The SPH discretisation (sph/sph.hpp) on the paper's flyer scene and small variants:
// construction and parameters, conservation, the paper's oscillations, the accuracy of issue 3
// (SPH + widened FCT with gradient correction), contact (separation), walls, viscosity.
// Reference numbers are the contract's measures (core/diagnostics.hpp) against the exact
// solution (core/exact.hpp). Every run here takes well under a second in Release.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstring>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/diagnostics.hpp"
#include "core/discretisation.hpp"
#include "core/errors.hpp"
#include "core/exact.hpp"
#include "core/integrator.hpp"
#include "core/scene.hpp"
#include "core/simd.hpp"
#include "sph/register.hpp"
#include "sph/sph.hpp"

#ifndef FCTLAB_SOURCE_DIR
#define FCTLAB_SOURCE_DIR "."
#endif

namespace fctlab {
namespace {

/// Whether a and b hold the same doubles bit for bit (signed zeros and NaN payloads included).
bool same(std::span<const double> a, std::span<const double> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

const std::string kFlyer = std::string(FCTLAB_SOURCE_DIR) + "/studies/scenes/flyer_impact.yaml";
constexpr double kImpact = 50.0;   // m/s, the flyer's speed
constexpr double kJump = 25.0;     // m/s, the velocity jump of the impact wave

struct Sim {
  explicit Sim(SceneFile f) : file(std::move(f)) {}
  SceneFile file;
  std::unique_ptr<Discretisation> d;
  sph::SphDiscretisation* sph = nullptr;
  std::unique_ptr<Integrator> integrator;
  Totals initial;
};

std::unique_ptr<Sim> build(const std::vector<std::string>& overrides,
                           const std::string& text = "") {
  sph::register_sph();
  auto s = std::make_unique<Sim>(text.empty()
                                     ? read_scene_file(kFlyer, overrides)
                                     : read_scene(load_scene_string(text, "test.yaml", overrides)));
  s->d = discretisations().at("sph", "method.discretisation").make(s->file.scene, s->file.method);
  s->file.finish();
  s->sph = dynamic_cast<sph::SphDiscretisation*>(s->d.get());
  const auto& ip = s->file.scene.method.integrator;
  s->integrator = make_integrator(ip.name, ip.cfl);
  std::vector<double> y(s->d->size());
  s->d->initial_state(y);
  s->initial = s->d->totals(y);
  s->integrator->init(*s->d, 0.0, y);
  return s;
}

FieldError error_at(Sim& s, double t, Field f) {
  s.integrator->advance_to(t, nullptr);
  ExactSolution exact(s.file.scene);
  return measure_error(s.d->profile(s.integrator->state()), exact, f, t,
                       s.file.scene.method.spacing);
}

double momentum(const Sim& s) { return s.d->totals(s.integrator->state()).momentum; }

/// Mean velocity of body b, m/s.
double mean_velocity(const Sim& s, int b) {
  const auto& body = s.sph->particles().bodies[static_cast<std::size_t>(b)];
  const auto y = s.integrator->state();
  const std::size_t n = s.sph->particles().size();
  double sum = 0;
  for (std::size_t i = body.first; i <= body.last(); ++i) sum += y[n + i];
  return sum / static_cast<double>(body.count);
}

// --- construction, layout, parameters ----------------------------------------------------

TEST(Sph, LayoutAndInitialState) {
  auto s = build({});
  const auto& p = s->sph->particles();
  ASSERT_EQ(p.size(), 960u);  // 0.02/1.25e-4 + 0.1/1.25e-4
  EXPECT_EQ(s->d->size(), 4 * 960u);
  const auto f = s->d->fields();
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0].name, "position");
  EXPECT_EQ(f[1].name, "velocity");
  EXPECT_EQ(f[2].name, "stress");
  EXPECT_EQ(f[3].name, "density");
  EXPECT_EQ(s->d->kick_range().offset, 960u);
  EXPECT_EQ(s->d->kick_range().size, 960u);
  // Profile: one point per particle, reference intervals tile [-0.02, 0.1] without gaps.
  const auto prof = s->d->profile(s->integrator->state());
  ASSERT_EQ(prof.size(), 960u);
  EXPECT_DOUBLE_EQ(prof.front().lo, -0.02);
  EXPECT_NEAR(prof.back().hi, 0.1, 1e-15);
  for (std::size_t i = 1; i < prof.size(); ++i) EXPECT_NEAR(prof[i].lo, prof[i - 1].hi, 1e-15);
  EXPECT_EQ(prof[159].velocity, 50.0);
  EXPECT_EQ(prof[160].velocity, 0.0);
  EXPECT_EQ(prof[160].body, 1);
  EXPECT_EQ(prof[500].density, 7800.0);
  EXPECT_EQ(prof[500].x, prof[500].X);
  // Totals per unit area: mass 7800 * 0.12, momentum 7800 * 0.02 * 50, no strain energy.
  EXPECT_NEAR(s->initial.mass, 936.0, 1e-9);
  EXPECT_NEAR(s->initial.momentum, 7800.0, 1e-9);
  EXPECT_NEAR(s->initial.kinetic_energy, 0.5 * 156.0 * 2500.0, 1e-6);
  EXPECT_EQ(s->initial.strain_energy, 0.0);
  // The contact is closed at the start (the faces touch).
  ASSERT_EQ(s->sph->contact().interfaces().size(), 1u);
  EXPECT_TRUE(s->sph->contact().closed(0));
}

TEST(Sph, ComponentsNameWhatWasBuilt) {
  auto s = build({"method.stabilisation=[viscosity, fct]", "method.sph.gradient_correction=true"});
  const auto c = s->d->components();
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0], "sph: 960 particles, cubic_spline, h = 1.2 dx, difference form");
  EXPECT_NE(c[1].find("2 free ends"), std::string::npos) << c[1];
  EXPECT_EQ(c[2], "gradient correction");
  EXPECT_EQ(c[3], "viscosity: Monaghan (1, 2)");
  EXPECT_EQ(c[4], "fct: widened (0.125, 0.125) on velocity and stress, 2 chains");
  EXPECT_EQ(c[5], "contact: separable");
  // Nothing that was not asked for.
  auto plain = build({});
  for (const auto& line : plain->d->components()) {
    EXPECT_EQ(line.find("viscosity"), std::string::npos) << line;
    EXPECT_EQ(line.find("fct"), std::string::npos) << line;
    EXPECT_EQ(line.find("correction"), std::string::npos) << line;
  }
  // Blocks of unused components are not read: resolved.yaml has method.sph, not the others.
  const std::string resolved = plain->file.resolved_yaml();
  EXPECT_NE(resolved.find("h_over_dx"), std::string::npos) << resolved;
  EXPECT_EQ(resolved.find("alpha"), std::string::npos) << resolved;
  EXPECT_EQ(resolved.find("antidiffusion"), std::string::npos) << resolved;
}

// --- disordered particles (method.sph.jitter, issue 5) ------------------------------------

TEST(Sph, JitterKeepsMassOrderAndFacesAndIsReproducible) {
  auto reg = build({});
  auto j = build({"method.sph.jitter.fraction=0.2", "method.sph.jitter.seed=7"});
  const auto& p = j->sph->particles();
  const auto& q = reg->sph->particles();
  ASSERT_EQ(p.size(), q.size());
  double largest = 0;
  for (const auto& b : p.bodies) {
    // End particles and their cells are those of the regular lattice (faces unchanged).
    EXPECT_EQ(p.X[b.first], q.X[b.first]);
    EXPECT_EQ(p.X[b.last()], q.X[b.last()]);
    double mass = 0;
    for (std::size_t i = b.first; i <= b.last(); ++i) {
      mass += p.mass[i];
      EXPECT_LT(p.lo[i], p.X[i]);
      EXPECT_LT(p.X[i], p.hi[i]);
      if (i > b.first) {
        EXPECT_NEAR(p.lo[i], p.hi[i - 1], 1e-15);
      }
      EXPECT_NEAR(p.mass[i], b.rho0 * (p.hi[i] - p.lo[i]), 1e-12);
      largest = std::max(largest, std::abs(p.X[i] - q.X[i]) / b.dx);
    }
    EXPECT_NEAR(mass, b.rho0 * b.dx * static_cast<double>(b.count), 1e-9);
  }
  EXPECT_LE(largest, 0.2);
  EXPECT_GT(largest, 0.15);  // 958 draws of up to 0.2: the largest comes close
  EXPECT_NEAR(j->initial.mass, reg->initial.mass, 1e-9);
  EXPECT_NEAR(j->initial.momentum, reg->initial.momentum, 1e-9);
  // The same seed gives the same particles; another seed others.
  auto again = build({"method.sph.jitter.fraction=0.2", "method.sph.jitter.seed=7"});
  auto other = build({"method.sph.jitter.fraction=0.2", "method.sph.jitter.seed=8"});
  EXPECT_EQ(again->sph->particles().X, p.X);
  EXPECT_NE(other->sph->particles().X, p.X);
  // Fraction 0 is the regular lattice, bit for bit.
  auto zero = build({"method.sph.jitter.fraction=0"});
  EXPECT_EQ(zero->sph->particles().X, q.X);
  EXPECT_EQ(zero->sph->particles().mass, q.mass);
  // Named in the components; absent from a scene that does not ask for it.
  bool named = false;
  for (const auto& line : j->d->components()) named = named || line.find("jitter") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_EQ(reg->file.resolved_yaml().find("jitter"), std::string::npos);
}

TEST(Sph, JitterOutOfRangeIsAnInputError) {
  EXPECT_THROW(build({"method.sph.jitter.fraction=0.5"}), InputError);
  EXPECT_THROW(build({"method.sph.jitter.fraction=-0.1"}), InputError);
  EXPECT_THROW(build({"method.sph.jitter.seed=-3"}), InputError);
  EXPECT_THROW(build({"method.sph.jitter.color=1"}), InputError);
}

TEST(Sph, DisorderedParticlesStillCarryTheWave) {
  // With gradient correction and widened FCT, 20 % disorder leaves the wave intact: L1
  // within 3x the regular lattice's, no overshoot beyond 5 % of the jump. (Measured at
  // 10 us: L1 0.55 % jittered against 0.59 % regular, but overshoot 2.8 % against 0.02 %:
  // disorder shows as noise that the FCT limiter, bounded by the disordered neighbours,
  // lets through.)
  const std::vector<std::string> base = {"method.stabilisation=fct", "method.sph.gradient_correction=true",
                                         "method.spacing=2.5e-4"};
  auto reg = build(base);
  auto with = base;
  with.push_back("method.sph.jitter.fraction=0.2");
  auto j = build(with);
  const FieldError er = error_at(*reg, 10e-6, Field::velocity);
  const FieldError ej = error_at(*j, 10e-6, Field::velocity);
  EXPECT_TRUE(std::isfinite(ej.L1));
  EXPECT_LT(ej.L1, 3.0 * er.L1) << ej.L1 / kImpact << " vs " << er.L1 / kImpact;
  EXPECT_LT(ej.overshoot, 0.05);
}

TEST(Sph, PostStepNamesCrossedParticlesAndNonFinitePositions) {
  auto s = build({});
  std::vector<double> y(s->d->size()), y_new(s->d->size());
  s->d->initial_state(y);
  const std::size_t i = 40;
  const auto message = [&](double xi) {
    y_new = y;
    y_new[i] = xi;
    try {
      s->d->post_step(1e-6, 1e-9, y, y_new);
    } catch (const NumericalError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(y[i + 2]).find("particles 40 and 41 crossed"), std::string::npos);
  // Without artificial viscosity the message says what crosses particles and what stops it
  // (outside sweep 9: steel on steel from about 1500 m/s); with it, it does not.
  EXPECT_NE(message(y[i + 2]).find("without artificial viscosity"), std::string::npos);
  auto viscous = build({"method.stabilisation=viscosity"});
  {
    std::vector<double> yv(viscous->d->size());
    viscous->d->initial_state(yv);
    std::vector<double> yv_new = yv;
    yv_new[i] = yv[i + 2];
    try {
      viscous->d->post_step(1e-6, 1e-9, yv, yv_new);
      ADD_FAILURE() << "crossed particles passed";
    } catch (const NumericalError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("particles 40 and 41 crossed"), std::string::npos) << m;
      EXPECT_EQ(m.find("without artificial viscosity"), std::string::npos) << m;
    }
  }
  const std::string nan = message(std::numeric_limits<double>::quiet_NaN());
  EXPECT_NE(nan.find("non-finite position (nan) of particle 40"), std::string::npos) << nan;
  EXPECT_EQ(message(y[i]), "no error");
}

TEST(Sph, BadParametersAreInputErrors) {
  for (const auto& o : std::vector<std::string>{
           "method.sph.kernel=gaussian", "method.sph.h_over_dx=0.5", "method.sph.h_over_dx=5",
           "method.sph.form=antisymmetric", "method.sph.gradient_correction=maybe",
           "method.sph.smoothing=2"}) {
    EXPECT_THROW(build({o}), InputError) << o;
  }
  EXPECT_THROW(build({"method.stabilisation=viscosity", "method.viscosity.alpha=-1"}), InputError);
  EXPECT_THROW(build({"method.stabilisation=fct", "method.fct.limiter=superbee"}), InputError);
  EXPECT_THROW(build({"method.stabilisation=fct", "method.fct.diffusion=0.7"}), InputError);
  try {
    build({"method.sph.kernel=gaussian"});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("method.sph.kernel"), std::string::npos) << e.what();
  }
}

TEST(Sph, KickAndDriftPartsMatchTheFullRightHandSide) {
  auto s = build({"method.stabilisation=viscosity", "method.sph.gradient_correction=true"});
  s->integrator->advance_to(4e-6, nullptr);
  const auto y = s->integrator->state();
  const std::size_t n = s->sph->particles().size();
  std::vector<double> full(y.size()), kick(y.size()), drift(y.size());
  s->d->rhs(4e-6, y, full);
  s->d->rhs_part(4e-6, y, kick, Discretisation::Part::kick);
  s->d->rhs_part(4e-6, y, drift, Discretisation::Part::drift);
  for (std::size_t i = 0; i < y.size(); ++i) {
    const bool in_kick = i >= n && i < 2 * n;
    EXPECT_EQ(full[i], in_kick ? kick[i] : drift[i]) << i;
  }
}

TEST(Sph, UniformRunLoopsGiveTheBitsOfTheGeneralLoop) {
  // The pair sums and the pair geometry take fixed-shape vectorised loops on uniform runs
  // (the interior of each body) and the general gathered loop elsewhere; switched off, every
  // particle takes the general one. Right-hand sides after the impact, and whole runs through
  // the impact and the reflection, must be bitwise the same, for the forms that use them.
  for (const std::vector<std::string>& o :
       {std::vector<std::string>{}, {"method.sph.gradient_correction=true"},
        {"method.stabilisation=fct", "method.sph.gradient_correction=true"},
        {"method.stabilisation=fct", "method.spacing=0.25e-3", "method.sph.h_over_dx=1.9"},
        {"method.stabilisation=fct", "method.spacing=0.25e-3", "method.sph.h_over_dx=2"},
        {"method.stabilisation=viscosity"}}) {
    SCOPED_TRACE(o.empty() ? std::string("pure") : o.front() + (o.size() > 1 ? " ..." : ""));
    auto fast = build(o);
    auto general = build(o);
    general->sph->set_uniform_runs(false);
    EXPECT_EQ(general->sph->uniform_run_count(), 0u);
    fast->integrator->advance_to(6e-6, nullptr);
    general->integrator->advance_to(6e-6, nullptr);
    EXPECT_TRUE(same(fast->integrator->state(), general->integrator->state()));
    const std::vector<double> y(fast->integrator->state().begin(), fast->integrator->state().end());
    std::vector<double> f1(y.size()), f2(y.size());
    fast->d->rhs(6e-6, y, f1);
    general->d->rhs(6e-6, y, f2);
    EXPECT_TRUE(same(f1, f2));
    for (const auto part : {Discretisation::Part::kick, Discretisation::Part::drift}) {
      fast->d->rhs_part(6e-6, y, f1, part);
      general->d->rhs_part(6e-6, y, f2, part);
      EXPECT_TRUE(same(f1, f2));
    }
    {  // The face particle at three times its density: the free surface (half its volume
       // m / rho beyond it) closer, so that the ghosts reach further in, to particles of the
       // runs among the ghost sources (at h = 1.2 dx: particle 2, at 2.33 dx from the ghost
       // of particle 0, inside the support 2.4 dx; at the reference density 3 dx).
      std::vector<double> yc = y;
      yc[3 * fast->sph->particles().size()] *= 3.0;
      fast->d->rhs(6e-6, yc, f1);
      general->d->rhs(6e-6, yc, f2);
      EXPECT_TRUE(same(f1, f2));
    }
    EXPECT_GT(fast->sph->uniform_run_count(), 0u);  // the fast loops really ran
    // The difference form without viscosity or correction takes the fused pass on the runs'
    // particles that no ghost mirrors (at h >= 1.9 dx runs begin among a face's ghost sources).
    bool fused = true;
    for (const std::string& set : o) {
      fused = fused && set != "method.sph.gradient_correction=true" &&
              set != "method.stabilisation=viscosity";
    }
    if (fused) {
      EXPECT_GT(fast->sph->fused_particle_count(), fast->sph->particles().size() / 2);
    }
    // No particle of a fused run is the source of an outer end's ghosts (always active).
    bool cut = false;
    for (const sph::UniformRun& run : fast->sph->uniform_runs()) {
      cut = cut || !run.fused;
      for (const sph::GhostSet& g : fast->sph->ghost_sets()) {
        if (g.interface() >= 0 || !run.fused) continue;
        for (int k = 0; k < g.count(); ++k) {
          EXPECT_FALSE(g.source(k) >= run.begin && g.source(k) < run.end) << g.source(k);
        }
      }
    }
    if (!o.empty() && o.back() == "method.sph.h_over_dx=2") {
      EXPECT_TRUE(cut);
    }
    fast->integrator->advance_to(28e-6, nullptr);
    general->integrator->advance_to(28e-6, nullptr);
    EXPECT_TRUE(same(fast->integrator->state(), general->integrator->state()));
  }
}

TEST(Sph, UniformRunsReadOneMaterialAndOneHOnlyWhereTheyAreOne) {
  // A uniform run reads M, rho0 (fused pass) and 1/h (geometry) once when they are one value
  // over the run (UniformRun::same_material, same_h). Across a bonded interface of two
  // materials whose spacings differ (dx 2e-4 against 1.995e-4 m) a run keeps its band but
  // not its material nor its h_ij: there each particle's own values must be read, and the
  // right-hand sides and runs must stay bitwise those of the general loop.
  const std::string scene = R"(scene: bonded_pair
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  alu:   {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}
bodies:
  - {name: a, material: steel, from: -0.02, to: 0.0, velocity: 20}
  - {name: b, material: alu, from: 0.0, to: 0.02}
interfaces: bonded
output: {times: [5e-6]}
method: {discretisation: sph, spacing: 2e-4}
)";
  for (const std::string& length : {std::string("0.02"), std::string("0.02015")}) {  // dx same, not
    SCOPED_TRACE(length);
    auto fast = build({"bodies.1.to=" + length}, scene);
    auto general = build({"bodies.1.to=" + length}, scene);
    general->sph->set_uniform_runs(false);
    const auto& p = fast->sph->particles();
    const std::size_t interface = p.bodies[1].first;
    bool crossing = false;
    for (const sph::UniformRun& run : fast->sph->uniform_runs()) {
      const bool crosses = run.begin < interface && run.end > interface;
      crossing = crossing || crosses;
      EXPECT_EQ(run.same_material, !crosses) << run.begin << " .. " << run.end;
      // 1/h_ij is one value over a run within one body; across bodies of different dx not
      EXPECT_EQ(run.same_h, !crosses || p.h[0] == p.h[p.size() - 1])
          << run.begin << " .. " << run.end;
    }
    EXPECT_TRUE(crossing);  // the interface lies inside a run, which is what is tested
    EXPECT_GT(fast->sph->fused_particle_count(), p.size() / 2);
    std::vector<double> y(fast->d->size()), f1(y.size()), f2(y.size());
    for (const double t : {2e-6, 5e-6}) {
      fast->integrator->advance_to(t, nullptr);
      general->integrator->advance_to(t, nullptr);
      EXPECT_TRUE(same(fast->integrator->state(), general->integrator->state()));
      std::copy(fast->integrator->state().begin(), fast->integrator->state().end(), y.begin());
      fast->d->rhs(t, y, f1);
      general->d->rhs(t, y, f2);
      EXPECT_TRUE(same(f1, f2));
    }
  }
}

TEST(Sph, VectorPairSumsGiveTheGeneralLoopsBitsAtEveryLengthAndAlignment) {
  // The fused pass of bands 1 and 2 runs in vectors of 2, 4 or 8 lanes (by instruction set),
  // from the first particle whose outputs lie on a vector boundary, the particles before and
  // after one by one, the terms of a pair formed once and read by its second particle from
  // the lanes before. Bars of 597 .. 605 particles (every run length modulo 8, runs over
  // several blocks of 256), one material and two bonded ones (a run across the interface
  // reads each particle's modulus), h = 0.7 dx (band 1) and 1.2 dx (band 2), a state with
  // every field varying, outputs at 8 offsets of a vector boundary: the right-hand side and
  // its kick and drift parts must be bitwise those of the general loop on every instruction
  // set. With the gradient correction (no fused pass) the same for its vectorised sums.
  const std::string one = R"(scene: bar
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  alu:   {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}
bodies:
  - {name: a, material: steel, from: 0.0, to: 0.03, velocity: 20}
output: {times: [1e-6]}
method: {discretisation: sph, spacing: 1e-4}
)";
  const std::string two = R"(scene: bonded_pair
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
  alu:   {model: linear_elastic, density: 2700, bulk_modulus: 76e9, shear_modulus: 26e9}
bodies:
  - {name: a, material: steel, from: -0.0299, to: 0.0, velocity: 20}
  - {name: b, material: alu, from: 0.0, to: 0.01}
interfaces: bonded
output: {times: [1e-6]}
method: {discretisation: sph, spacing: 1e-4}
)";
  for (const std::string* text : {&one, &two}) {
    for (const std::string h : {"0.7", "1.2"}) {
      for (int extra = 0; extra <= 8; ++extra) {
       for (const bool corrected : {false, true}) {
        const std::vector<std::string> o = {
            "method.sph.h_over_dx=" + h,
            text == &one ? fmt::format("bodies.0.to={:.4f}", 0.0297 + 1e-4 * extra)
                         : fmt::format("bodies.1.to={:.4f}", 0.0097 + 1e-4 * extra),
            fmt::format("method.sph.gradient_correction={}", corrected)};
        SCOPED_TRACE(o[0] + " " + o[1] + " " + o[2]);
        auto fast = build(o, *text);
        auto general = build(o, *text);
        general->sph->set_uniform_runs(false);
        const std::size_t n = fast->sph->particles().size();
        if (!corrected) {
          ASSERT_GT(fast->sph->fused_particle_count(), n / 2);
        }
        ASSERT_GT(fast->sph->uniform_run_count(), 0u);
        std::vector<double> y(fast->d->size());
        fast->d->initial_state(y);
        const double dx = 1e-4;
        for (std::size_t i = 0; i < n; ++i) {
          const double a = static_cast<double>(i);
          y[i] += 1e-3 * dx * std::sin(2.1 * a);          // m
          y[n + i] += std::sin(0.37 * a);                  // m/s
          y[2 * n + i] += 1e8 * std::cos(0.91 * a);        // Pa
          y[3 * n + i] *= 1.0 + 1e-3 * std::sin(1.3 * a);  // kg/m^3
        }
        std::vector<double> f_general(y.size()), buffer(y.size() + 8);
        simd::for_each_isa([&](simd::Isa isa) {
          SCOPED_TRACE(simd::isa_name(isa));
          for (const auto part : {std::optional<Discretisation::Part>{},
                                  std::optional{Discretisation::Part::kick},
                                  std::optional{Discretisation::Part::drift}}) {
            std::fill(f_general.begin(), f_general.end(), 0.0);  // parts write their fields
            if (part) {
              general->d->rhs_part(0.0, y, f_general, *part);
            } else {
              general->d->rhs(0.0, y, f_general);
            }
            for (std::size_t off = 0; off < 8; ++off) {
              const std::span<double> f(buffer.data() + off, y.size());
              std::fill(f.begin(), f.end(), 0.0);
              if (part) {
                fast->d->rhs_part(0.0, y, f, *part);
              } else {
                fast->d->rhs(0.0, y, f);
              }
              EXPECT_TRUE(same(f, f_general)) << "offset " << off;
            }
          }
        });
       }
      }
    }
  }
}

TEST(Sph, EveryInstructionSetGivesTheSameBits) {
  // The vectorised loops (core/simd.hpp: baseline, AVX2, AVX-512 where the CPU has them) must
  // give bitwise the same right-hand sides and whole runs, for the forms whose loops differ.
  for (const std::vector<std::string>& o :
       {std::vector<std::string>{}, {"method.sph.gradient_correction=true"},
        {"method.stabilisation=fct", "method.spacing=0.25e-3", "method.sph.h_over_dx=1.9"},
        {"method.sph.kernel=wendland_c2", "method.sph.h_over_dx=1.5"},
        {"method.stabilisation=viscosity"}}) {
    SCOPED_TRACE(o.empty() ? std::string("pure") : o.front() + (o.size() > 1 ? " ..." : ""));
    std::vector<double> y_ref, f_ref;
    simd::for_each_isa([&](simd::Isa isa) {
      SCOPED_TRACE(simd::isa_name(isa));
      auto run = build(o);
      run->integrator->advance_to(6e-6, nullptr);
      const std::vector<double> y(run->integrator->state().begin(),
                                  run->integrator->state().end());
      std::vector<double> f(y.size());
      run->d->rhs(6e-6, y, f);
      if (y_ref.empty()) {
        y_ref = y;
        f_ref = f;
        return;
      }
      EXPECT_TRUE(same(y, y_ref));
      EXPECT_TRUE(same(f, f_ref));
    });
  }
}

TEST(Sph, InteriorStalenessTestOfUniformRunsMatchesTheList) {
  // On uniform runs the staleness test of the neighbour list looks at particle i + B + 1 (a
  // fixed offset: rebuild_active makes the window's end part of a run's definition), the
  // general loop at the list's window end. A particle in the middle of a body brought just
  // inside, then just outside, the support radius 2h of particle k (h = 1.2 dx, B = 2) must
  // rebuild the list, then not, and give the bits of the general loop either way.
  for (const double gap : {2.38, 2.42}) {  // x_{k+3} - x_k in units of dx
    SCOPED_TRACE(gap);
    auto fast = build({"method.sph.h_over_dx=1.2"});
    auto general = build({"method.sph.h_over_dx=1.2"});
    general->sph->set_uniform_runs(false);
    ASSERT_GT(fast->sph->uniform_run_count(), 0u);
    std::vector<double> y(fast->d->size());
    fast->d->initial_state(y);
    const std::size_t n = fast->d->fields().front().size, k = 3 * n / 4;
    const double dx = y[k + 1] - y[k];
    y[k + 3] = y[k] + gap * dx;
    const long f0 = fast->sph->neighbours().builds(), g0 = general->sph->neighbours().builds();
    std::vector<double> f1(y.size()), f2(y.size());
    fast->d->rhs(0.0, y, f1);
    general->d->rhs(0.0, y, f2);
    const long rebuilds = gap < 2.4 ? 1 : 0;
    EXPECT_EQ(fast->sph->neighbours().builds() - f0, rebuilds);
    EXPECT_EQ(general->sph->neighbours().builds() - g0, rebuilds);
    EXPECT_EQ(std::memcmp(f1.data(), f2.data(), f1.size() * sizeof(double)), 0);
  }
}

TEST(Sph, UniformMotionIsAnEquilibrium) {
  // One body translating with free ends: every rate but dx/dt = v is zero, to round-off, in
  // both forms and with the correction (the free-surface ghosts copy the velocity).
  const std::string bar = R"(
materials: {steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}}
bodies: [{material: steel, from: 0.0, to: 0.01, velocity: 30}]
output: {times: [1e-6]}
method: {discretisation: sph, spacing: 1.25e-4}
)";
  for (const auto& form : {"difference", "symmetric"}) {
    auto s = build({std::string("method.sph.form=") + form, "method.sph.gradient_correction=true"},
                   bar);
    std::vector<double> y(s->d->size()), f(s->d->size());
    s->d->initial_state(y);
    s->d->rhs(0.0, y, f);
    const std::size_t n = s->sph->particles().size();
    for (std::size_t i = 0; i < n; ++i) {
      EXPECT_EQ(f[i], 30.0);
      EXPECT_NEAR(f[n + i], 0.0, 1e-9) << form << " " << i;      // m/s^2
      EXPECT_NEAR(f[2 * n + i], 0.0, 1e-3) << form << " " << i;  // Pa/s (M dv/dx ~ 1e18 scale)
      EXPECT_NEAR(f[3 * n + i], 0.0, 1e-12) << form << " " << i;
    }
  }
}

TEST(Sph, GradientCorrectionNormalisesTheLattice) {
  // Interior L_i = 1 / 1.0224 (DESIGN.md Facts: cubic spline at h = 1.2 dx), and ~1 at the
  // free ends too, thanks to the ghosts.
  auto s = build({"method.sph.gradient_correction=true"});
  std::vector<double> y(s->d->size()), f(s->d->size());
  s->d->initial_state(y);
  s->d->rhs(0.0, y, f);
  const auto L = s->sph->gradient_normalisation();
  EXPECT_NEAR(L[500], 1.0 / 1.0224, 5e-4);
  EXPECT_NEAR(L[0], L[500], 1e-12);    // left free end, mirrored lattice is complete
  EXPECT_NEAR(L[959], L[500], 1e-12);  // right free end
  EXPECT_NEAR(L[159], L[500], 1e-12);  // the closed contact is a continuum
}

// --- conservation ---------------------------------------------------------------------------

TEST(Sph, SymmetricFormConservesMomentumWithFreeEndsAndContact) {
  // Free-end ghosts (sigma_g = -sigma_k) give pair forces that cancel exactly (the distance
  // of (i, ghost k) equals that of (k, ghost i)); the contact opens at ~6 us, so the interface
  // faces' ghosts are exercised too. 1e-12 relative: round-off of ~1000 steps is ~1e-15.
  for (const bool corrected : {false, true}) {
    auto s = build({"method.sph.form=symmetric",
                    std::string("method.sph.gradient_correction=") + (corrected ? "true" : "false")});
    s->integrator->advance_to(10e-6, nullptr);
    EXPECT_NEAR(momentum(*s) / s->initial.momentum, 1.0, 1e-12) << corrected;
    EXPECT_GE(s->sph->contact().interfaces()[0].openings, 1);
  }
}

TEST(Sph, SymmetricFormWarnsAtDensityJumps) {
  // sph.cpp, SphOptions::read: the symmetric form is not zero-order consistent across a
  // density jump (measured unstable from ratios of about 1.6); one material: no warning.
  EXPECT_TRUE(build({"method.sph.form=symmetric"})->file.warnings().empty());
  const std::vector<std::string> al = {
      "materials.al={model: linear_elastic, density: 2700, bulk_modulus: 76e9, "
      "shear_modulus: 26e9}",
      "bodies.1.material=al"};
  auto sets = al;
  sets.push_back("method.sph.form=symmetric");
  const auto s = build(sets);
  ASSERT_EQ(s->file.warnings().size(), 1u);
  EXPECT_NE(s->file.warnings()[0].find("method.sph.form: form symmetric at the interface of "
                                       "'flyer' and 'target' (density ratio 2.89)"),
            std::string::npos)
      << s->file.warnings()[0];
  EXPECT_TRUE(build(al)->file.warnings().empty());  // the difference form (the default)
}

TEST(Sph, DifferenceFormDoesNotConserveMomentum) {
  // Paper eq. 3 is not conservative (DESIGN.md Facts): the same check fails by far.
  auto s = build({});
  s->integrator->advance_to(10e-6, nullptr);
  EXPECT_GT(std::abs(momentum(*s) / s->initial.momentum - 1.0), 1e-6);
}

TEST(Sph, FctConservesMomentumOfTheSymmetricForm) {
  // FCT fluxes act on m_i v_i (lumped masses), so the symmetric form stays conservative.
  auto s = build({"method.sph.form=symmetric", "method.stabilisation=fct",
                  "method.sph.gradient_correction=true"});
  s->integrator->advance_to(10e-6, nullptr);
  EXPECT_NEAR(momentum(*s) / s->initial.momentum, 1.0, 1e-12);
}

TEST(Sph, WallImpulseBalancesMomentum) {
  // A bar pushed against a fixed wall (left) or driven by a moving one: with the symmetric
  // form the momentum change equals the accumulated wall impulse to round-off.
  const std::string bar = R"(
materials: {steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}}
bodies: [{material: steel, from: 0.0, to: 0.05, velocity: -10}]
boundaries: {left: fixed, right: free}
output: {times: [12e-6]}
method: {discretisation: sph, spacing: 1.25e-4, sph: {form: symmetric, gradient_correction: true}}
)";
  for (const auto& left : {"fixed", "{velocity: 5}"}) {
    auto s = build({std::string("boundaries.left=") + left}, bar);
    s->integrator->advance_to(12e-6, nullptr);
    const double dp = momentum(*s) - s->initial.momentum;
    EXPECT_GT(std::abs(dp), 1000.0) << left;  // the wall did push (Pa s)
    EXPECT_NEAR(s->d->boundary_impulse(), dp, 1e-12 * std::abs(s->initial.momentum) + 1e-9)
        << left;
    // And the face particle moves with the wall (within the unstabilised oscillation, ~4 %
    // of the velocity jump at the wall, 10 or 15 m/s).
    const bool fixed = std::string(left) == "fixed";
    EXPECT_NEAR(s->integrator->state()[s->sph->particles().size()], fixed ? 0.0 : 5.0,
                0.06 * (fixed ? 10.0 : 15.0))
        << left;
  }
}

// --- the paper's problem ------------------------------------------------------------------

TEST(Sph, PureSphOscillatesAsInThePaper) {
  // Paper Fig. 1: dispersive oscillations behind the loading and the unloading waves.
  auto s = build({});
  const FieldError e10 = error_at(*s, 10e-6, Field::velocity);
  EXPECT_GT(e10.overshoot, 0.15) << e10.overshoot;  // measured 0.27 of the jump
  EXPECT_GT(e10.undershoot, 0.15) << e10.undershoot;
  const FieldError e28 = error_at(*s, 28e-6, Field::velocity);
  EXPECT_GT(e28.overshoot, 0.15) << e28.overshoot;
}

/// Issue 3: SPH + widened FCT with gradient correction, spacing 1.25e-4 m, Courant 0.5,
/// leapfrog: over- and undershoot at most 1 % of the jump, L1 at most 1 % of the impact speed.
/// Measured: L1 0.40 % / 0.60 %, overshoot <= 0.01 %, undershoot <= 0.1 % at 10 / 28 us.
TEST(Sph, Issue3AccuracyWithWidenedFctAndGradientCorrection) {
  auto s = build({"method.stabilisation=fct", "method.fct.limiter=widened",
                  "method.sph.gradient_correction=true", "method.integrator.name=leapfrog",
                  "method.integrator.cfl=0.5", "method.spacing=1.25e-4"});
  for (double t : {10e-6, 28e-6}) {
    const FieldError v = error_at(*s, t, Field::velocity);
    EXPECT_LE(v.overshoot, 0.01) << t;
    EXPECT_LE(v.undershoot, 0.01) << t;
    EXPECT_LE(v.L1 / kImpact, 0.01) << t;
    const FieldError sg = error_at(*s, t, Field::stress);
    EXPECT_LE(sg.overshoot, 0.01) << t;
    EXPECT_LE(sg.undershoot, 0.01) << t;
  }
  // The flyer separated at rest (exact: v = 0 after the release returns at 6.09 us).
  EXPECT_LT(std::abs(mean_velocity(*s, 0)), 0.01 * kImpact);
  EXPECT_LT(std::abs(momentum(*s) / s->initial.momentum - 1.0), 5e-3);  // difference form
}

TEST(Sph, WithoutGradientCorrectionTheWaveRunsFast) {
  // The 2.2 % fast wave (DESIGN.md Facts) costs accuracy that grows with time: at 28 us the
  // L1 error of the same FCT run without correction is several times larger (measured 3.4 %
  // against 0.6 %).
  auto s = build({"method.stabilisation=fct"});
  EXPECT_GT(error_at(*s, 28e-6, Field::velocity).L1 / kImpact, 0.02);
}

TEST(Sph, BorisBookFctKeepsTheOscillation) {
  // DESIGN.md Facts: at h = 1.2 dx, eq. 9 leaves most of the oscillation; eq. 11 removes it
  // (previous test). Measured: overshoot 0.23 of the jump.
  auto s = build({"method.stabilisation=fct", "method.fct.limiter=boris_book",
                  "method.sph.gradient_correction=true"});
  EXPECT_GT(error_at(*s, 10e-6, Field::velocity).overshoot, 0.1);
}

TEST(Sph, ViscositySmoothsButSmears) {
  // Paper Fig. 2: Monaghan viscosity removes most of the oscillation but smears the fronts.
  auto s = build({"method.stabilisation=viscosity", "method.sph.gradient_correction=true"});
  const FieldError v = error_at(*s, 10e-6, Field::velocity);
  EXPECT_LE(v.overshoot, 0.02);
  EXPECT_LE(v.undershoot, 0.02);  // measured 0.9 %
  EXPECT_GT(v.front_width, 20.0);  // spacings; widened FCT: ~12
  // Its explicit limit is tighter than dx/c at alpha = 1 (Gershgorin bound: 0.93 dx/c).
  const double dt_wave = 1.25e-4 / 6565.6;
  EXPECT_LT(s->d->max_stable_dt(s->integrator->state()), dt_wave);
  EXPECT_GT(s->d->max_stable_dt(s->integrator->state()), 0.5 * dt_wave);
}

TEST(Sph, CourantNumberOneIsDxOverC) {
  auto s = build({});
  EXPECT_NEAR(s->d->max_stable_dt(s->integrator->state()), 1.25e-4 / 6565.6, 1e-4 * 1.9e-8);
}

// --- contact --------------------------------------------------------------------------------

TEST(Sph, TouchingBodiesMovingApartStartOpenAndStayStressFree) {
  // -5 | +5 m/s, touching, separable: the exact solution has no stress at all. The interface
  // starts open (closed, the first step made tension: a pulse of 30 MPa at this spacing before
  // it opened; found by fuzzing). Touching bodies at rest, or approaching, start closed.
  const std::string scene = R"(scene: apart
materials:
  steel: {model: linear_elastic, density: 7800, bulk_modulus: 222.5e9, shear_modulus: 85.3e9}
bodies:
  - {name: a, material: steel, from: -0.02, to: 0.0, velocity: -5}
  - {name: b, material: steel, from: 0.0, to: 0.02, velocity: 5}
output: {times: [5e-6]}
method: {discretisation: sph, spacing: 2e-4}
)";
  auto s = build({}, scene);
  EXPECT_FALSE(s->sph->contact().closed(0));
  s->integrator->advance_to(5e-6, nullptr);
  EXPECT_FALSE(s->sph->contact().closed(0));
  double smax = 0;
  for (const auto& p : s->d->profile(s->integrator->state())) smax = std::max(smax, std::abs(p.stress));
  EXPECT_EQ(smax, 0.0);
  EXPECT_EQ(mean_velocity(*s, 0), -5.0);
  EXPECT_EQ(mean_velocity(*s, 1), 5.0);
  auto rest = build({"bodies.0.velocity=0", "bodies.1.velocity=0"}, scene);
  EXPECT_TRUE(rest->sph->contact().closed(0));
  auto impact = build({"bodies.0.velocity=5", "bodies.1.velocity=-5"}, scene);
  EXPECT_TRUE(impact->sph->contact().closed(0));
}

TEST(Sph, AClosedInterfaceAtAStiffnessJumpStaysClosedUnderCompression) {
  // Magnesium on tungsten (impedance ratio 11), pure SPH: the exact interface is compressed
  // throughout. With the plain mean of the face particles' stresses the tungsten side's ringing
  // opened and closed it 13 times and the run gained 24 % energy, the bonded one 0.1 % (a sweep
  // of unseen scenes, 2026-12-18); weighted by the impedances (sph/contact.hpp) it stays closed
  // and the separable run is the bonded one.
  const std::string scene = R"(scene: mg_on_w
materials:
  mg: {model: linear_elastic, density: 1740, bulk_modulus: 45e9, shear_modulus: 17e9}
  w:  {model: linear_elastic, density: 19300, bulk_modulus: 310e9, shear_modulus: 161e9}
bodies:
  - {name: flyer,  material: mg, from: -0.0018, to: 0.0, velocity: 1.04}
  - {name: target, material: w,  from: 0.0,     to: 0.0045}
output: {times: [2.9e-7]}
method: {discretisation: sph, spacing: 2.15e-5}
)";
  auto sep = build({}, scene);
  auto bon = build({"interfaces=bonded"}, scene);
  sep->integrator->advance_to(2.9e-7, nullptr);
  bon->integrator->advance_to(2.9e-7, nullptr);
  EXPECT_TRUE(sep->sph->contact().closed(0));
  EXPECT_EQ(sep->sph->contact().interfaces()[0].openings, 0);
  const double e_sep = sep->d->totals(sep->integrator->state()).energy();
  const double e_bon = bon->d->totals(bon->integrator->state()).energy();
  EXPECT_LT(std::abs(e_sep / sep->initial.energy() - 1), 0.01);
  EXPECT_NEAR(e_sep, e_bon, 1e-9 * e_bon);
}

TEST(Sph, SeparableFlyerStaysAtRestBondedFlyerIsPulled) {
  // After 30.5 us the reflected tension reaches the interface. Separable: it cannot pass, the
  // flyer stays at rest (exact 0); bonded: the tension pulls the flyer along (exact mean
  // 21.9 m/s at 40 us). Coarser spacing (2.5e-4 m) to keep the test fast.
  auto sep = build({"method.spacing=2.5e-4", "method.stabilisation=fct",
                    "method.sph.gradient_correction=true"});
  sep->integrator->advance_to(40e-6, nullptr);
  EXPECT_FALSE(sep->sph->contact().closed(0));
  EXPECT_LT(std::abs(mean_velocity(*sep, 0)), 0.01 * kImpact);
  auto bon = build({"method.spacing=2.5e-4", "method.stabilisation=fct",
                    "method.sph.gradient_correction=true", "interfaces=bonded"});
  bon->integrator->advance_to(40e-6, nullptr);
  EXPECT_GT(mean_velocity(*bon, 0), 0.3 * kImpact);
  EXPECT_TRUE(bon->sph->contact().interfaces().empty());
  EXPECT_EQ(bon->d->components().back(), "contact: bonded");
}

TEST(Sph, BodiesStartingApartCloseTheGap) {
  // A 0.25 mm gap closes at 5 us: the contact closes, the neighbour list is rebuilt once to
  // take the new cross-interface pairs, and the result is the touching one shifted by 5 us.
  auto s = build({"bodies.0.from=-0.02025", "bodies.0.to=-0.00025", "method.stabilisation=fct",
                  "method.sph.gradient_correction=true"});
  EXPECT_FALSE(s->sph->contact().closed(0));
  const long builds0 = s->sph->neighbours().builds();
  const FieldError v = error_at(*s, 15e-6, Field::velocity);
  EXPECT_GE(s->sph->contact().interfaces()[0].closings, 1);
  EXPECT_GT(s->sph->neighbours().builds(), builds0);
  EXPECT_LE(v.L1 / kImpact, 0.01);
  EXPECT_LE(v.overshoot, 0.01);
}

// --- stability in tension -------------------------------------------------------------------

TEST(Sph, DifferenceFormIsStableInTension) {
  // A flyer moving away from a bonded target loads both with tension.
  auto s = build({"interfaces=bonded", "bodies.0.velocity=-50", "method.stabilisation=fct",
                  "method.sph.gradient_correction=true"});
  const FieldError v = error_at(*s, 10e-6, Field::velocity);
  EXPECT_LE(v.L1 / kImpact, 0.01);
  EXPECT_LE(v.overshoot, 0.01);
}

TEST(Sph, SymmetricFormHasTheTensileInstability) {
  // Known limitation (Swegle, Hicks & Attaway 1995): the symmetric form is unstable where
  // sigma W'' > 0, i.e. in tension for the cubic spline at h = 1.2 dx (W'' > 0 at q = 0.83).
  // Compression is fine (same run with +50 m/s: overshoot 0.27 like the difference form).
  // No artificial stress (Monaghan 2000) is implemented; this test documents it.
  auto s = build({"interfaces=bonded", "bodies.0.velocity=-50", "method.sph.form=symmetric"});
  EXPECT_GT(error_at(*s, 10e-6, Field::velocity).overshoot, 0.5);  // measured 0.74
}

}  // namespace
}  // namespace fctlab
