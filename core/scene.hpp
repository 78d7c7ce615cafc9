#pragma once
// The scene of CONTRACT.md, validated: materials, bodies (left to right), boundaries,
// interfaces, times, and the method. Method-specific blocks (method.sph, method.fct, ...)
// are read by the components that use them, through `SceneFile::method`.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/material.hpp"
#include "core/params.hpp"
#include "core/registry.hpp"

namespace fctlab {

struct NamedMaterial {
  std::string name;
  std::shared_ptr<const Material> model;
};

struct Body {
  std::string name;
  int material = 0;       ///< index into Scene::materials
  double from = 0, to = 0;  ///< reference extent, m
  double velocity = 0;    ///< initial velocity, m/s
  double length() const { return to - from; }
};

struct Boundary {
  enum class Kind { free, fixed, velocity };
  Kind kind = Kind::free;
  double velocity = 0;  ///< m/s, for Kind::velocity (fixed is velocity 0 with Kind::fixed)
  /// The prescribed velocity, or nullopt-like NaN for a free end.
  bool prescribes_velocity() const { return kind != Kind::free; }
  double prescribed_velocity() const { return kind == Kind::fixed ? 0.0 : velocity; }
};

enum class InterfaceKind { separable, bonded };

struct Stabilisation {
  bool viscosity = false;
  bool fct = false;
  std::string text() const;  ///< "none", "viscosity", "fct" or "[viscosity, fct]"
};

struct IntegratorSpec {
  std::string name = "leapfrog";
  double cfl = 0.5;  ///< Courant number: dt = cfl * discretisation.max_stable_dt
};

struct MethodSpec {
  std::string discretisation = "sph";
  double spacing = 0;  ///< particle / cell spacing in the reference state, m
  IntegratorSpec integrator;
  Stabilisation stabilisation;
};

struct Scene {
  std::string name;
  std::string file;
  std::vector<NamedMaterial> materials;
  std::vector<Body> bodies;
  Boundary left, right;
  InterfaceKind interfaces = InterfaceKind::separable;
  double end_time = 0;                ///< s
  std::vector<double> output_times;   ///< s, increasing, each <= end_time
  MethodSpec method;

  const Material& material_of(const Body& b) const { return *materials[b.material].model; }
  /// True when every material is linear, so core/exact can solve the scene.
  bool all_linear() const;
  double reference_length() const { return bodies.back().to - bodies.front().from; }
  /// The scene's velocity scale, m/s: the spread of the initial body velocities and the
  /// prescribed end velocities (the impact speed of a flyer scene); 1 m/s if that is zero.
  double velocity_scale() const;
};

/// A scene read from a file: the validated Scene plus the parameter views that components
/// read their own blocks from. Call `finish()` after every component was built.
struct SceneFile {
  Scene scene;
  Params root;
  Params method;      ///< the `method` block (discretisation reads sph/fd/fv/viscosity/fct)
  Params integrator;  ///< the `method.integrator` block (integrators read their options)

  /// Warns for optional method blocks nobody read, then rejects unknown keys everywhere.
  void finish();
  /// The resolved scene (every default filled in) as YAML text.
  std::string resolved_yaml() const;
  const std::vector<std::string>& warnings() const { return root.context()->warnings; }
};

/// Checks of an optional method block (sph, fd, fv, viscosity, fct) that the scene's method
/// does not use, by the reader of the component that would use it (fd/ and sph/ register
/// them): the block is still ignored (a warning), but its keys and values must be valid, as
/// CONTRACT.md asks of every key (an unknown key in an unused block was only the warning;
/// the contract audit of 2026-12-17). The check reads a detached view of `method`.
using MethodBlockCheck = std::function<void(const Scene&, Params& method)>;
Registry<MethodBlockCheck>& method_block_checks();

/// Reads and validates the core of a scene. Throws InputError (exit status 2).
SceneFile read_scene(Params root);
SceneFile read_scene_file(const std::string& file, const OverrideList& overrides);

}  // namespace fctlab
