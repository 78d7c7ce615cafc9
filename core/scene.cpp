#include "core/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <set>

#include <unistd.h>

#include "core/discretisation.hpp"
#include "core/errors.hpp"

namespace fctlab {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Optional blocks of `method` that belong to particular components. A block that the
/// chosen method does not read is a warning (issue 2), so --set can switch methods.
const std::vector<std::string> kOptionalMethodBlocks = {"sph", "fd", "fv", "viscosity", "fct"};

Boundary read_boundary(Params& p, const std::string& key) {
  Boundary b;
  YAML::Node n = p.raw(key, "free", key + " end: free | fixed | {velocity: V}");
  if (!n.IsDefined() || n.IsNull()) {
    p.set_resolved(key, YAML::Node("free"));
    return b;
  }
  if (n.IsScalar()) {
    const std::string s = n.Scalar();
    if (s == "free") {
      b.kind = Boundary::Kind::free;
    } else if (s == "fixed") {
      b.kind = Boundary::Kind::fixed;
    } else {
      p.fail(key, fmt::format("unknown boundary '{}'; expected free, fixed or {{velocity: V}}", s));
    }
    p.set_resolved(key, YAML::Node(s));
    return b;
  }
  if (n.IsMap()) {
    Params bp(n, p.key_path(key), p.context());
    b.kind = Boundary::Kind::velocity;
    b.velocity = bp.require_number("velocity", -kInf, kInf, "prescribed end velocity, m/s");
    bp.finish();
    YAML::Node out(YAML::NodeType::Map);
    out["velocity"] = yaml_number(b.velocity);
    p.set_resolved(key, out);
    return b;
  }
  p.fail(key, "expected free, fixed or {velocity: V}");
}

}  // namespace

std::string Stabilisation::text() const {
  if (viscosity && fct) return "[viscosity, fct]";
  if (viscosity) return "viscosity";
  if (fct) return "fct";
  return "none";
}

bool Scene::all_linear() const {
  return std::all_of(materials.begin(), materials.end(),
                     [](const NamedMaterial& m) { return m.model->is_linear(); });
}

double Scene::velocity_scale() const {
  double lo = bodies.empty() ? 0.0 : bodies.front().velocity, hi = lo;
  for (const auto& b : bodies) {
    lo = std::min(lo, b.velocity);
    hi = std::max(hi, b.velocity);
  }
  for (const Boundary* e : {&left, &right}) {
    if (!e->prescribes_velocity()) continue;
    lo = std::min(lo, e->prescribed_velocity());
    hi = std::max(hi, e->prescribed_velocity());
  }
  return hi - lo > 0 ? hi - lo : 1.0;
}

double max_points_in_memory(double bytes_per_point) {
  const double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
                        static_cast<double>(::sysconf(_SC_PAGE_SIZE));  // bytes
  return (memory > 0 ? memory : 1e9) / bytes_per_point;
}

void check_memory_fits(const Scene& s, Params& method, double bytes_per_point,
                       const std::string& what) {
  // Resource guard: a spacing so fine that the run cannot fit in memory is an out-of-range
  // value (exit 2), not an allocation failure later.
  double points = 0;
  for (const auto& b : s.bodies) points += b.length() / s.method.spacing;
  const double max_points = max_points_in_memory(bytes_per_point);
  if (!(points <= max_points)) {
    method.fail(
        "spacing",
        fmt::format("spacing {} m gives {:.3g} points: more than this machine's memory "
                    "holds (about {:.3g} points at {:.0f} bytes each, the peak per point of {})",
                    format_number(s.method.spacing), points, max_points, bytes_per_point, what));
  }
}

SceneFile read_scene(Params root) {
  SceneFile f{Scene{}, root, root, root};
  Scene& s = f.scene;
  s.file = root.context()->file;
  const std::string stem = std::filesystem::path(s.file).stem().string();
  s.name = root.get<std::string>("scene", stem.empty() ? "scene" : stem,
                                 "scene name, used for the default output folder");
  if (s.name.empty() || s.name.find('/') != std::string::npos || s.name == "." || s.name == "..") {
    root.fail("scene",
              "expected a plain name (a folder name under out/: not empty, '.' or '..', no '/')");
  }

  // --- materials ---
  Params mats = root.child("materials", "named materials, each {model: NAME, ...}");
  if (!root.has("materials")) root.fail("materials", "missing required block (named materials)");
  YAML::Node mnode = root.raw("materials", "", "named materials");
  if (!mnode.IsMap() || mnode.size() == 0) root.fail("materials", "expected at least one material");
  for (auto it = mnode.begin(); it != mnode.end(); ++it) {
    const std::string name = it->first.Scalar();
    Params mp = mats.child(name, "material " + name);
    const std::string model = mp.require<std::string>("model", "material model name");
    const auto& entry = material_models().at(model, mp.where("model"));
    s.materials.push_back({name, entry.make(mp)});
  }

  // --- bodies ---
  auto bodies = root.list("bodies", "bodies, left to right, touching or apart", true);
  std::set<std::string> names;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    Params& bp = bodies[i];
    Body b;
    b.name = bp.get<std::string>("name", fmt::format("body{}", i), "body name");
    if (!names.insert(b.name).second) bp.fail("name", fmt::format("duplicate body name '{}'", b.name));
    const std::string mat = bp.require<std::string>("material", "name of a material above");
    auto mit = std::find_if(s.materials.begin(), s.materials.end(),
                            [&](const NamedMaterial& m) { return m.name == mat; });
    if (mit == s.materials.end()) {
      std::vector<std::string> known;
      for (const auto& m : s.materials) known.push_back(m.name);
      bp.fail("material", fmt::format("unknown material '{}'; defined: {}", mat,
                                      fmt::join(known, ", ")));
    }
    b.material = static_cast<int>(mit - s.materials.begin());
    b.from = bp.require_number("from", -kInf, kInf, "left end in the reference state, m");
    b.to = bp.require_number("to", -kInf, kInf, "right end in the reference state, m");
    b.velocity = bp.get_number("velocity", 0.0, -kInf, kInf, "initial velocity, m/s");
    if (!(b.to > b.from)) {
      bp.fail("to", fmt::format("body '{}' must have positive length: to = {} <= from = {}", b.name,
                                format_number(b.to), format_number(b.from)));
    }
    if (i > 0 && b.from < s.bodies.back().to) {
      const Body& prev = s.bodies.back();
      // Wholly to the left of the body before it (a list out of order), or overlapping it.
      const std::string where =
          b.to <= prev.from
              ? fmt::format("lies left of body '{}' ({} .. {}), which the list puts before it",
                            prev.name, format_number(prev.from), format_number(prev.to))
              : fmt::format("starts at {} inside body '{}', which ends at {}",
                            format_number(b.from), prev.name, format_number(prev.to));
      bp.fail("from", fmt::format("body '{}' {}: bodies must be ordered left to right without "
                                  "overlap",
                                  b.name, where));
    }
    s.bodies.push_back(b);
  }

  // --- boundaries and interfaces ---
  Params bnd = root.child("boundaries", "end conditions: free | fixed | {velocity: V}");
  s.left = read_boundary(bnd, "left");
  s.right = read_boundary(bnd, "right");
  const std::string iface = root.get_choice(
      "interfaces", "separable", {"separable", "bonded"},
      "contact between neighbouring bodies: separable carries compression only");
  s.interfaces = iface == "bonded" ? InterfaceKind::bonded : InterfaceKind::separable;
  if (s.interfaces == InterfaceKind::bonded) {
    for (std::size_t i = 1; i < s.bodies.size(); ++i) {
      if (s.bodies[i].from != s.bodies[i - 1].to) {
        root.fail("interfaces", fmt::format("bonded bodies must touch: '{}' ends at {} but '{}' "
                                            "starts at {}",
                                            s.bodies[i - 1].name, format_number(s.bodies[i - 1].to),
                                            s.bodies[i].name, format_number(s.bodies[i].from)));
      }
    }
  }

  // --- times ---
  Params out = root.child("output", "what is written and when");
  const bool has_end = root.has("end_time");
  std::vector<double> times;
  YAML::Node tnode = out.raw("times", "[end_time]", "profile output times, s, increasing");
  if (tnode.IsDefined() && !tnode.IsNull()) {
    if (!tnode.IsSequence() && !tnode.IsScalar()) out.fail("times", "expected a list of times");
    // The items as a list of their own (a copy of YAML::Node handles, not of the nodes: an
    // assignment to a Node that refers to tnode would overwrite tnode itself in the scene's
    // tree, and the scalar's line with it).
    std::vector<YAML::Node> items;
    if (tnode.IsScalar()) {
      items.push_back(tnode);
    } else {
      for (std::size_t i = 0; i < tnode.size(); ++i) items.push_back(tnode[i]);
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
      double t = 0;
      try {
        t = items[i].as<double>();
      } catch (const YAML::Exception&) {
        out.fail("times", fmt::format("item {} is not a number", i));
      }
      if (!std::isfinite(t) || t < 0) {
        out.fail("times", fmt::format("item {} must be a time >= 0, s (0: the initial state)", i));
      }
      if (!times.empty() && t <= times.back()) out.fail("times", "times must be strictly increasing");
      times.push_back(t);
    }
  }
  if (times.empty() && !has_end) root.fail("output", "give output.times or end_time (s)");
  if (!times.empty() && !(times.back() > 0) && !has_end) {
    out.fail("times", "the last output time must be > 0, or give end_time (s)");
  }
  s.end_time = root.get_positive("end_time", times.empty() ? 0.0 : times.back(),
                                 "final time, s (defaults to the last output time)");
  if (times.empty()) times.push_back(s.end_time);
  if (times.back() > s.end_time) {
    out.fail("times", fmt::format("output time {} is after end_time {}", format_number(times.back()),
                                  format_number(s.end_time)));
  }
  s.output_times = times;
  YAML::Node tout(YAML::NodeType::Sequence);
  for (double t : times) tout.push_back(yaml_number(t));
  tout.SetStyle(YAML::EmitterStyle::Flow);
  out.set_resolved("times", tout);

  // --- method ---
  Params m = root.child("method", "discretisation, spacing, integrator, stabilisation");
  f.method = m;
  s.method.discretisation = m.get<std::string>("discretisation", "sph", "sph | fd | fv");
  s.method.spacing = m.require_positive("spacing", "particle / cell spacing in the reference state, m");
  for (const auto& b : s.bodies) {
    // (with the round-off of the body's end coordinates: a body 4 spacings long far from the
    // origin reads as 3.99999 spacings)
    const double coord_tol =
        8 * std::numeric_limits<double>::epsilon() * std::max(std::abs(b.from), std::abs(b.to));
    if (b.length() < 4 * s.method.spacing * (1 - 1e-12) - coord_tol) {
      m.fail("spacing", fmt::format("spacing {} m gives fewer than 4 points in body '{}' of length "
                                    "{} m",
                                    format_number(s.method.spacing), b.name, format_number(b.length())));
    }
  }
  check_memory_fits(s, m, kBytesPerPointExplicit, "an explicit run");
  Params ip = m.child("integrator", "time integrator: {name: NAME, cfl: C, ...}");
  f.integrator = ip;
  const auto pref = preferred_integrators().find(s.method.discretisation);
  const std::string default_integrator =
      pref != preferred_integrators().end() ? pref->second : "leapfrog";
  s.method.integrator.name = ip.get<std::string>(
      "name", default_integrator,
      "any name `fctlab list` shows (default: leapfrog; forward_euler for fv, its one-step update)");
  s.method.integrator.cfl = ip.get_number("cfl", 0.5, 0.0, 10.0, "Courant number of the fixed step");
  if (!(s.method.integrator.cfl > 0)) ip.fail("cfl", "the Courant number must be positive");

  YAML::Node stab =
      m.raw("stabilisation", "none", "none | viscosity | fct | [viscosity, fct]");
  std::vector<std::string> items;
  if (stab.IsDefined() && !stab.IsNull()) {
    if (stab.IsScalar()) {
      items.push_back(stab.Scalar());
    } else if (stab.IsSequence()) {
      for (std::size_t i = 0; i < stab.size(); ++i) {
        if (!stab[i].IsScalar()) m.fail("stabilisation", "expected names in the list");
        items.push_back(stab[i].Scalar());
      }
    } else {
      m.fail("stabilisation", "expected none, viscosity, fct or [viscosity, fct]");
    }
  }
  for (std::size_t k = 0; k < items.size(); ++k) {
    const std::string& it = items[k];
    for (std::size_t q = 0; q < k; ++q) {
      if (items[q] == it) {  // [viscosity, viscosity] read as viscosity (contract audit)
        m.fail("stabilisation", fmt::format("'{}' is listed twice; expected none, viscosity, "
                                            "fct or [viscosity, fct]",
                                            it));
      }
    }
    if (it == "viscosity") {
      s.method.stabilisation.viscosity = true;
    } else if (it == "fct") {
      s.method.stabilisation.fct = true;
    } else if (it != "none" || items.size() > 1) {
      m.fail("stabilisation", fmt::format("unknown stabilisation '{}'; expected none, viscosity, "
                                          "fct or [viscosity, fct]",
                                          it));
    }
  }
  const Stabilisation& st = s.method.stabilisation;
  if (st.viscosity && st.fct) {
    YAML::Node both(YAML::NodeType::Sequence);
    both.push_back("viscosity");
    both.push_back("fct");
    both.SetStyle(YAML::EmitterStyle::Flow);
    m.set_resolved("stabilisation", both);
  } else {
    m.set_resolved("stabilisation", YAML::Node(st.text()));
  }
  return f;
}

SceneFile read_scene_file(const std::string& file, const OverrideList& overrides) {
  return read_scene(load_scene_file(file, overrides));
}

Registry<MethodBlockCheck>& method_block_checks() {
  static Registry<MethodBlockCheck> r("method block check");
  return r;
}

void SceneFile::finish() {
  for (const auto& b : kOptionalMethodBlocks) {
    if (!method.was_read(b)) {
      if (method.has(b) && method_block_checks().contains(b)) {
        Params view = method.detached();
        method_block_checks().at(b, b).make(scene, view);
        view.finish_child(b);
      }
      method.ignore(b, fmt::format("not used by discretisation '{}' with stabilisation {}",
                                   scene.method.discretisation, scene.method.stabilisation.text()));
    }
  }
  root.finish();
}

std::string SceneFile::resolved_yaml() const {
  YAML::Emitter e;
  e << root.resolved();
  return std::string(e.c_str()) + "\n";
}

}  // namespace fctlab
