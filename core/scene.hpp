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

/// Peak resident memory per point of a run, bytes, measured (max RSS over 1e6 points, one
/// output time, 2026-12-18; an outside sweep had found 600-780 B against the 512 B the guard
/// had assumed): explicit integrators on FD / FV / SPH at h = 1.2 dx up to 680 B (the
/// SUNDIALS and PETSc explicit adapters 570-630 on FD); implicit ones up to 1530 (ARKODE
/// SDIRK on SPH). SPH adds about 180 B per unit of h/dx beyond 1.2 (its neighbour pairs).
inline constexpr double kBytesPerPointExplicit = 768;
inline constexpr double kBytesPerPointImplicit = 2048;
inline constexpr double kBytesPerPointPerSphH = 320;  ///< per unit of h_over_dx above 1.2

/// This machine's physical memory over `bytes_per_point`: the most points that fit.
double max_points_in_memory(double bytes_per_point);

/// Refuses (Params::fail on method.spacing, status 2) a scene whose points at
/// `bytes_per_point` would not fit in this machine's physical memory; `what` names the
/// figure ("an explicit run").
void check_memory_fits(const Scene& s, Params& method, double bytes_per_point,
                       const std::string& what);

/// Reads and validates the core of a scene. Throws InputError (exit status 2).
SceneFile read_scene(Params root);
SceneFile read_scene_file(const std::string& file, const OverrideList& overrides);

}  // namespace fctlab
