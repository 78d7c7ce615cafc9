#pragma once
// Declared parameters (DESIGN.md style 3, after deal.II's ParameterAcceptor): each component
// reads its own keys from its block of the scene, next to the code that uses them, with a
// default and a doc string. The reader
//   - validates type and range and throws InputError naming file, key path and line;
//   - records every key it was asked for, so that `finish()` can reject unknown keys and list
//     the allowed ones (CONTRACT.md: unknown keys are errors);
//   - builds the resolved tree (every default filled in) that is saved as resolved.yaml;
//   - records the doc string of every key for `fctlab check`.
// A block that the scene provides but the chosen method does not use is `ignore()`d: a
// warning, not an error, so that --set can switch methods on one file (issue 2).
#include <yaml-cpp/yaml.h>

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace fctlab {

/// One documented key, as `fctlab check` prints it.
struct ParamDoc {
  std::string path;           ///< dotted key path, e.g. method.sph.h_over_dx
  std::string default_value;  ///< "" when the key is required
  std::string doc;
};

/// One PATH=VALUE override of a scene (or study) key and where it came from, for messages:
/// "--set" (the command line, and the default), "--study-set", or the study file's line and
/// key that asked for it (an outside sweep of study files, 2026-12-18: a study's own `set`
/// items were reported as "(--set)", with no line).
struct Override {
  std::string text;  ///< PATH=VALUE
  std::string origin = "--set";
  Override(std::string t) : text(std::move(t)) {}  // NOLINT: a text is an override from --set
  Override(const char* t) : text(t) {}             // NOLINT
  Override(std::string t, std::string from) : text(std::move(t)), origin(std::move(from)) {}
};

/// The overrides of one read, in order (later ones win): texts (each from "--set"), or
/// Overrides with their origins.
struct OverrideList {
  std::vector<Override> items;
  OverrideList() = default;
  OverrideList(std::initializer_list<Override> l) : items(l) {}                   // NOLINT
  OverrideList(const std::vector<Override>& v) : items(v) {}                      // NOLINT
  OverrideList(const std::vector<std::string>& v) : items(v.begin(), v.end()) {}  // NOLINT
};

/// Shared state of one scene read: the file name, the keys set on the command line,
/// the warnings and the documentation gathered so far.
struct ParamContext {
  std::string file;                      ///< scene file name for messages
  std::map<std::string, std::string> overridden;  ///< dotted path -> its Override::origin
  std::vector<std::string> warnings;     ///< blocks present but not used by the method
  std::vector<ParamDoc> docs;            ///< every key that was read, in reading order
};

/// A view of one YAML mapping of the scene, at a dotted key path.
class Params {
 public:
  /// `node` must be a mapping or null (an omitted block). Throws InputError otherwise.
  Params(YAML::Node node, std::string path, std::shared_ptr<ParamContext> ctx);
  Params(const Params&) = default;
  /// Rebinds (YAML::Node's own operator= would overwrite the viewed node's content).
  Params& operator=(const Params& other);

  /// Optional key with a default. T is double, int, bool or std::string.
  template <class T>
  T get(const std::string& key, const T& fallback, const std::string& doc);
  /// Required key.
  template <class T>
  T require(const std::string& key, const std::string& doc);

  /// Optional number with the range lo <= value <= hi (use +-infinity for open ends).
  double get_number(const std::string& key, double fallback, double lo, double hi,
                    const std::string& doc);
  double require_number(const std::string& key, double lo, double hi, const std::string& doc);
  /// Strictly positive finite number.
  double require_positive(const std::string& key, const std::string& doc);
  double get_positive(const std::string& key, double fallback, const std::string& doc);
  /// A name out of `allowed`; the error lists them.
  std::string get_choice(const std::string& key, const std::string& fallback,
                         const std::vector<std::string>& allowed, const std::string& doc);

  bool has(const std::string& key) const;
  /// True once a component asked for `key` (present or not).
  bool was_read(const std::string& key) const { return used_->count(key) > 0; }
  /// The raw node of a key (for polymorphic values, e.g. `boundaries.left: {velocity: 3}`).
  /// Marks the key as read; the caller must validate it and record its resolved value with
  /// `set_resolved`.
  YAML::Node raw(const std::string& key, const std::string& fallback = "",
                 const std::string& doc = "");
  void set_resolved(const std::string& key, const YAML::Node& value);

  /// Sub-block (a mapping), empty when the scene omits it.
  Params child(const std::string& key, const std::string& doc);
  /// A sequence of mappings (e.g. bodies). Throws if the key is not a sequence, or when
  /// `required` if it is absent or empty.
  std::vector<Params> list(const std::string& key, const std::string& doc, bool required);
  /// A block the scene provides but the method will not use: warn and drop it from resolved.
  void ignore(const std::string& key, const std::string& why);

  /// Rejects keys that were never read, here and in every child taken from this view.
  void finish() const;
  /// finish() of the children taken for `key` only.
  void finish_child(const std::string& key) const;
  /// A view of the same input with a context of its own (what it reads is not recorded in
  /// this one's docs, warnings or resolved tree): to check a block without using it.
  Params detached() const;

  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const;
  /// "file:line: key path" prefix for messages about `key` (or about this block if empty).
  std::string where(const std::string& key = "") const;
  /// Throws InputError "<where>: <message>".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  /// The resolved mapping (defaults filled). Shared with the parent's tree.
  YAML::Node resolved() const { return out_; }
  const std::shared_ptr<ParamContext>& context() const { return ctx_; }

 private:
  /// "file:line: kp" for the node n at key path kp, or "file (origin): kp" when an override
  /// set kp or a block holding it.
  std::string located(const std::string& kp, const YAML::Node& n) const;
  YAML::Node in_;
  YAML::Node out_;
  std::string path_;
  std::shared_ptr<ParamContext> ctx_;
  std::shared_ptr<std::set<std::string>> used_;
  std::shared_ptr<std::vector<Params>> children_;
  /// For a block the file leaves out: "; ... 'methd' ..." when its parent has a key that looks
  /// like a misspelling of its name, appended to the messages of its missing keys.
  std::string absent_hint_;

  YAML::Node lookup(const std::string& key) const;
  /// The misspelling hint for a missing `key` here (absent_hint_ in a block the file omits).
  std::string missing_hint(const std::string& key) const;
  void record(const std::string& key, const std::string& fallback, const std::string& doc);
};

/// What a YAML file holds, for the messages of the loaders (a study file is read by the same
/// loader as a scene, and its errors must not call it a scene).
enum class YamlDocument { scene, study };

/// Loads a scene file and applies --set overrides ("a.b.0.c=VALUE", VALUE read as a YAML
/// scalar), returning the root block. Throws InputError for unreadable files (a directory
/// too), YAML syntax errors (with line), binary content, a second YAML document, a
/// non-mapping top level, repeated keys, merge keys (`<<`), an alias inside the block it
/// names or aliases expanding past 100000 blocks, or a malformed override.
Params load_scene_file(const std::string& file, const OverrideList& overrides,
                       YamlDocument document = YamlDocument::scene);

/// The same from a string (tests).
Params load_scene_string(const std::string& text, const std::string& name,
                         const OverrideList& overrides,
                         YamlDocument document = YamlDocument::scene);

/// Formats a double so that it reads back to the same value (messages, CSV columns): the
/// shortest round-trip form, e.g. "4e-06", "0.5".
std::string format_number(double value);
/// The same for resolved.yaml: format_number with a decimal point in every mantissa that has
/// an exponent ("4e-06" -> "4.0e-06"), the form YAML 1.1 readers (PyYAML's safe_load) also
/// take as a number; YAML 1.2 (yaml-cpp) reads both. The same value.
std::string yaml_number(double value);

}  // namespace fctlab
