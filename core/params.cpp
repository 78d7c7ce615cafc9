#include "core/params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include <yaml-cpp/eventhandler.h>

#include "core/errors.hpp"

namespace fctlab {

namespace {

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return fmt::format("'{}'", n.Scalar());
}

template <class T>
const char* type_name();
template <>
const char* type_name<double>() { return "a number"; }
template <>
const char* type_name<int>() { return "an integer"; }
template <>
const char* type_name<bool>() { return "true or false"; }
template <>
const char* type_name<std::string>() { return "a name (text)"; }

template <class T>
std::string to_text(const T& v) {
  if constexpr (std::is_same_v<T, double>) {
    return yaml_number(v);  // (the resolved tree's numbers)
  } else if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_same_v<T, int>) {
    return std::to_string(v);
  } else {
    return v;
  }
}

std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

}  // namespace

std::string format_number(double value) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, value);  // shortest round-trip form
  return std::string(buf, res.ptr);
}

std::string yaml_number(double value) {
  std::string s = format_number(value);
  const std::size_t e = s.find('e');
  if (e != std::string::npos && s.find('.') == std::string::npos) s.insert(e, ".0");
  return s;
}

Params::Params(YAML::Node node, std::string path, std::shared_ptr<ParamContext> ctx)
    : in_(node),
      out_(YAML::NodeType::Map),
      path_(std::move(path)),
      ctx_(std::move(ctx)),
      used_(std::make_shared<std::set<std::string>>()),
      children_(std::make_shared<std::vector<Params>>()) {
  if (in_.IsDefined() && !in_.IsNull() && !in_.IsMap()) {
    throw InputError(fmt::format("{}: expected a mapping of keys, got {}", where(), describe(in_)));
  }
  if (in_.IsMap()) {
    for (auto it = in_.begin(); it != in_.end(); ++it) {
      if (!it->first.IsScalar()) {
        throw InputError(fmt::format("{}: keys must be plain names", where()));
      }
    }
  }
}

Params& Params::operator=(const Params& other) {
  if (this == &other) return *this;
  in_.reset(other.in_);
  out_.reset(other.out_);
  path_ = other.path_;
  ctx_ = other.ctx_;
  used_ = other.used_;
  children_ = other.children_;
  absent_hint_ = other.absent_hint_;
  return *this;
}

namespace {

/// Levenshtein distance of two short key names.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// "; the block has 'methd' (line 12), a misspelling of 'method'?" when `block` holds a key
/// other than `key` within a third of its length in edits (at least 1), else "". A missing
/// required key was reported as missing when the file had it misspelt (`methd:` gave
/// "method.spacing: missing required key"; the contract audit of 2026-12-17).
std::string misspelling_hint(const YAML::Node& block, const std::string& key) {
  if (!block.IsMap()) return "";
  const std::size_t limit = std::max<std::size_t>(1, key.size() / 3);
  for (auto it = block.begin(); it != block.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    const std::string& k = it->first.Scalar();
    if (k == key || edit_distance(k, key) > limit) continue;
    const YAML::Mark m = it->first.Mark();
    return fmt::format("; the block has '{}'{}, a misspelling of '{}'?", k,
                       m.is_null() ? std::string() : fmt::format(" (line {})", m.line + 1), key);
  }
  return "";
}

}  // namespace

std::string Params::missing_hint(const std::string& key) const {
  return absent_hint_.empty() ? misspelling_hint(in_, key) : absent_hint_;
}

std::string Params::key_path(const std::string& key) const {
  if (key.empty()) return path_;
  return path_.empty() ? key : path_ + "." + key;
}

std::string Params::where(const std::string& key) const {
  const YAML::Node found = key.empty() ? YAML::Node(YAML::NodeType::Undefined) : lookup(key);
  // A missing key points at its block. (A missing key's node is a yaml-cpp "zombie": it may
  // be tested with IsDefined() but neither assigned nor reset.)
  return located(key_path(key), found.IsDefined() ? found : in_);
}

std::string Params::located(const std::string& kp, const YAML::Node& n) const {
  int line = -1;
  if (n.IsDefined() && !n.Mark().is_null()) line = n.Mark().line + 1;
  // The override that set this key or a block holding it (`--set 'bodies.0={...}'`: its
  // nodes' lines are those of the value's own text; they had been reported as the file's).
  auto set = ctx_->overridden.end();
  for (std::string p = kp; set == ctx_->overridden.end();) {
    set = ctx_->overridden.find(p);
    const auto dot = p.rfind('.');
    if (dot == std::string::npos) break;
    p.resize(dot);
  }
  std::string loc = ctx_->file;
  if (set != ctx_->overridden.end()) {
    loc += " (" + set->second + ")";
  } else if (line > 0) {
    loc += fmt::format(":{}", line);
  }
  return kp.empty() ? loc : fmt::format("{}: {}", loc, kp);
}

void Params::fail(const std::string& key, const std::string& message) const {
  throw InputError(fmt::format("{}: {}", where(key), message));
}

YAML::Node Params::lookup(const std::string& key) const {
  if (!in_.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& c = in_;  // const access never inserts keys
  return c[key];
}

bool Params::has(const std::string& key) const {
  YAML::Node n = lookup(key);
  return n.IsDefined();
}

void Params::record(const std::string& key, const std::string& fallback, const std::string& doc) {
  used_->insert(key);
  const std::string kp = key_path(key);
  for (const auto& d : ctx_->docs)
    if (d.path == kp) return;
  ctx_->docs.push_back({kp, fallback, doc});
}

template <class T>
static T convert(const Params& p, const std::string& key, const YAML::Node& n) {
  if (!n.IsScalar()) p.fail(key, fmt::format("expected {}, got {}", type_name<T>(), describe(n)));
  try {
    if constexpr (std::is_same_v<T, std::string>) {
      return n.Scalar();
    } else {
      // A quoted scalar ("7800", yaml-cpp's tag "!") or one tagged !!str is text in YAML;
      // as<T> converted it anyway (the contract audit of 2026-12-17: a wrong type is bad input).
      if (n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str") {
        p.fail(key, fmt::format("expected {}, got the text {} (quoted or tagged !!str; write "
                                "the value without quotes)",
                                type_name<T>(), describe(n)));
      }
      return n.as<T>();
    }
  } catch (const YAML::Exception&) {
    p.fail(key, fmt::format("expected {}, got {}", type_name<T>(), describe(n)));
  }
}

template <class T>
T Params::get(const std::string& key, const T& fallback, const std::string& doc) {
  record(key, to_text(fallback), doc);
  YAML::Node n = lookup(key);
  T v = n.IsDefined() ? convert<T>(*this, key, n) : fallback;
  if constexpr (std::is_same_v<T, double>) {
    if (!std::isfinite(v)) fail(key, "expected a finite number");
  }
  out_[key] = to_text(v);
  return v;
}

template <class T>
T Params::require(const std::string& key, const std::string& doc) {
  record(key, "", doc);
  YAML::Node n = lookup(key);
  if (!n.IsDefined()) {
    fail(key, fmt::format("missing required key ({}: {}){}", type_name<T>(), doc, missing_hint(key)));
  }
  T v = convert<T>(*this, key, n);
  if constexpr (std::is_same_v<T, double>) {
    if (!std::isfinite(v)) fail(key, "expected a finite number");
  }
  out_[key] = to_text(v);
  return v;
}

template double Params::get<double>(const std::string&, const double&, const std::string&);
template int Params::get<int>(const std::string&, const int&, const std::string&);
template bool Params::get<bool>(const std::string&, const bool&, const std::string&);
template std::string Params::get<std::string>(const std::string&, const std::string&,
                                              const std::string&);
template double Params::require<double>(const std::string&, const std::string&);
template int Params::require<int>(const std::string&, const std::string&);
template bool Params::require<bool>(const std::string&, const std::string&);
template std::string Params::require<std::string>(const std::string&, const std::string&);

static void check_range(const Params& p, const std::string& key, double v, double lo, double hi) {
  if (v < lo || v > hi) {
    std::string range;
    if (std::isinf(lo) && std::isinf(hi)) {
      range = "a finite number";
    } else if (std::isinf(hi)) {
      range = fmt::format("a number >= {}", format_number(lo));
    } else if (std::isinf(lo)) {
      range = fmt::format("a number <= {}", format_number(hi));
    } else {
      range = fmt::format("a number in [{}, {}]", format_number(lo), format_number(hi));
    }
    p.fail(key, fmt::format("value {} is out of range: expected {}", format_number(v), range));
  }
}

double Params::get_number(const std::string& key, double fallback, double lo, double hi,
                          const std::string& doc) {
  const double v = get<double>(key, fallback, doc);
  check_range(*this, key, v, lo, hi);
  return v;
}

double Params::require_number(const std::string& key, double lo, double hi,
                              const std::string& doc) {
  const double v = require<double>(key, doc);
  check_range(*this, key, v, lo, hi);
  return v;
}

double Params::require_positive(const std::string& key, const std::string& doc) {
  const double v = require<double>(key, doc);
  if (!(v > 0)) fail(key, fmt::format("value {} must be positive", format_number(v)));
  return v;
}

double Params::get_positive(const std::string& key, double fallback, const std::string& doc) {
  const double v = get<double>(key, fallback, doc);
  if (!(v > 0)) fail(key, fmt::format("value {} must be positive", format_number(v)));
  return v;
}

std::string Params::get_choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed, const std::string& doc) {
  const std::string v = get<std::string>(key, fallback, doc + " (one of: " + join(allowed) + ")");
  for (const auto& a : allowed)
    if (a == v) return v;
  fail(key, fmt::format("unknown name '{}'; expected one of: {}", v, join(allowed)));
}

YAML::Node Params::raw(const std::string& key, const std::string& fallback,
                       const std::string& doc) {
  record(key, fallback, doc);
  return lookup(key);
}

void Params::set_resolved(const std::string& key, const YAML::Node& value) { out_[key] = value; }

Params Params::child(const std::string& key, const std::string& doc) {
  record(key, "{}", doc);
  YAML::Node n = lookup(key);
  if (n.IsDefined() && !n.IsNull() && !n.IsMap()) {
    fail(key, fmt::format("expected a mapping of keys, got {}", describe(n)));
  }
  Params c(n.IsDefined() ? n : YAML::Node(YAML::NodeType::Undefined), key_path(key), ctx_);
  if (!n.IsDefined()) c.absent_hint_ = missing_hint(key);  // for its own missing keys
  out_[key] = YAML::Node(YAML::NodeType::Map);
  c.out_.reset(out_[key]);
  children_->push_back(c);
  return c;
}

std::vector<Params> Params::list(const std::string& key, const std::string& doc, bool required) {
  record(key, required ? "" : "[]", doc);
  YAML::Node n = lookup(key);
  std::vector<Params> items;
  if (!n.IsDefined() || n.IsNull()) {
    if (required) fail(key, fmt::format("missing required list ({}){}", doc, missing_hint(key)));
    return items;
  }
  if (!n.IsSequence()) fail(key, fmt::format("expected a list, got {}", describe(n)));
  // A required list that is empty is as missing as an absent one (`scenes: []` in a study had
  // failed later with an empty reason: an outside sweep of study files, 2026-12-18).
  if (required && n.size() == 0)
    fail(key, fmt::format("an empty list; expected at least one item ({})", doc));
  out_[key] = YAML::Node(YAML::NodeType::Sequence);
  YAML::Node seq = out_[key];
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YAML::Node& cn = n;
    YAML::Node item = cn[i];
    const std::string ip = key_path(key) + "." + std::to_string(i);
    if (!item.IsMap()) {
      throw InputError(
          fmt::format("{}: expected a mapping of keys, got {}", located(ip, item), describe(item)));
    }
    Params c(item, ip, ctx_);
    seq.push_back(YAML::Node(YAML::NodeType::Map));
    c.out_.reset(seq[i]);
    children_->push_back(c);
    items.push_back(c);
  }
  return items;
}

void Params::ignore(const std::string& key, const std::string& why) {
  used_->insert(key);
  if (has(key)) ctx_->warnings.push_back(fmt::format("{}: block ignored: {}", where(key), why));
}

void Params::finish_child(const std::string& key) const {
  const std::string kp = key_path(key);
  for (const auto& c : *children_)
    if (c.path_ == kp) c.finish();
}

Params Params::detached() const {
  auto ctx = std::make_shared<ParamContext>();
  ctx->file = ctx_->file;
  ctx->overridden = ctx_->overridden;
  return Params(in_, path_, ctx);
}

void Params::finish() const {
  if (in_.IsMap()) {
    for (auto it = in_.begin(); it != in_.end(); ++it) {
      const std::string k = it->first.Scalar();
      if (!used_->count(k)) {
        std::vector<std::string> allowed(used_->begin(), used_->end());
        fail(k, allowed.empty()
                    ? std::string("unknown key; this block takes no keys")
                    : fmt::format("unknown key '{}'; allowed here: {}", k, join(allowed)));
      }
    }
  }
  for (const auto& c : *children_) c.finish();
}

// ---------------------------------------------------------------------------------------------

namespace {

bool looks_binary(const std::string& text) {
  for (unsigned char ch : text) {
    if (ch == 0) return true;
    if (ch < 0x09 || (ch > 0x0d && ch < 0x20 && ch != 0x1b)) return true;
  }
  return false;
}

/// The offset of the first byte of `text` that is not part of well-formed UTF-8 (Unicode 15,
/// table 3-7: no overlong forms, no surrogates, nothing above U+10FFFF), or npos. A scene's
/// strings reach summary.json, whose writer (nlohmann::json) throws on such bytes: a scene
/// with a name in Latin-1 passed `check` and then failed its run with status 1 (found by a
/// sweep of unseen scenes). Hand-written (the table's rules in a few lines): none of the
/// project's libraries reports where a text stops being UTF-8.
std::size_t invalid_utf8_at(const std::string& text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = b[i];
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xbf;  // the range of the second byte
    if (c < 0x80) {
      len = 1;
    } else if (c >= 0xc2 && c <= 0xdf) {
      len = 2;
    } else if (c >= 0xe0 && c <= 0xef) {
      len = 3;
      if (c == 0xe0) lo = 0xa0;  // no overlong forms
      if (c == 0xed) hi = 0x9f;  // no surrogates
    } else if (c >= 0xf0 && c <= 0xf4) {
      len = 4;
      if (c == 0xf0) lo = 0x90;
      if (c == 0xf4) hi = 0x8f;  // nothing above U+10FFFF
    } else {
      return i;
    }
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      const unsigned d = b[i + k];
      if (k == 1 ? (d < lo || d > hi) : (d < 0x80 || d > 0xbf)) return i;
    }
    i += len;
  }
  return std::string::npos;
}

/// Parser events of one document: whether it holds anything but a null, and the line where.
struct DocumentProbe : YAML::EventHandler {
  bool content = false;
  int line = 0;
  void seen(const YAML::Mark& m) {
    if (!content) line = m.line + 1;
    content = true;
  }
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { seen(m); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    seen(m);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    seen(m);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    seen(m);
  }
  void OnMapEnd() override {}
};

/// YAML allows each key once per mapping, but yaml-cpp keeps both entries of a repeated key
/// and looks up the first: a scene saying `density: 2700, density: 27000` ran with 2700 and
/// no word. Refused here, with the line of the repeat.
///
/// The same walk bounds what aliases can do: an alias to a block that contains it (`a: &a
/// {b: *a}`) made this recursion run until the stack overflowed (a segmentation fault), and
/// nested aliases (`a1: &a1 [*a0, *a0, ...]`, ten levels) expand exponentially: both are
/// refused with a message (found by the contract audit of 2026-12-17).
struct KeyWalk {
  const std::string& file;
  std::vector<YAML::Node> ancestors;  ///< the blocks that contain the one being walked
  std::size_t blocks = 0;             ///< blocks walked so far, aliases expanded
  bool lines = true;                  ///< the marks are lines of `file` (not of a --set value)
  static constexpr std::size_t kMaxBlocks = 100000;  ///< a scene or study has hundreds
};

/// The same walk refuses tags outside YAML's core schema (`density: !foo 7800`,
/// `!!binary`), which yaml-cpp keeps but this reader does not interpret: the value was read
/// as if the tag were not there (a sweep of unseen scenes, 2026-12-18). Untagged nodes carry
/// "?" (plain) or "!" (quoted); the core tags (!!float, !!int, ...) state a type, which the
/// readers check as they read (convert: !!str on a number is text).
void check_no_tag(const YAML::Node& n, const std::string& path, const KeyWalk& w,
                  const std::string& at) {
  const std::string& tag = n.Tag();
  if (tag.empty() || tag == "?" || tag == "!") return;
  const std::string core = "tag:yaml.org,2002:";  // how yaml-cpp spells !!float, !!str, ...
  const bool is_core = tag.rfind(core, 0) == 0;
  const std::string name = is_core ? tag.substr(core.size()) : tag;
  for (const char* known : {"str", "int", "float", "bool", "null", "map", "seq"})
    if (is_core && name == known) return;
  throw InputError(fmt::format("{}{}: {}: a YAML tag ('{}'), which this reader does not "
                               "interpret; expected the value without it (or one of YAML's "
                               "core tags: !!str, !!int, !!float, !!bool, !!null, !!map, !!seq)",
                               w.file, at, path.empty() ? "(top level)" : path,
                               is_core ? "!!" + name : tag));
}

void check_unique_keys(const YAML::Node& n, const std::string& path, KeyWalk& w) {
  const auto at = [&](const YAML::Mark& m) {
    return m.is_null() || !w.lines ? std::string() : ":" + std::to_string(m.line + 1);
  };
  check_no_tag(n, path, w, at(n.Mark()));
  if (!n.IsSequence() && !n.IsMap()) return;
  for (const auto& a : w.ancestors) {
    if (a.is(n)) {
      throw InputError(fmt::format("{}{}: {}: an alias refers to a block that contains it (a "
                                   "cycle); expected aliases to blocks outside themselves",
                                   w.file, at(n.Mark()), path.empty() ? "(top level)" : path));
    }
  }
  if (++w.blocks > KeyWalk::kMaxBlocks) {
    throw InputError(fmt::format("{}: {}: more than {} blocks once its aliases are expanded; "
                                 "expected a file of ordinary size (nested aliases multiply)",
                                 w.file, path.empty() ? "(top level)" : path, KeyWalk::kMaxBlocks));
  }
  w.ancestors.push_back(n);
  if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i)
      check_unique_keys(n[i], path.empty() ? std::to_string(i) : path + "." + std::to_string(i),
                        w);
  } else {
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      if (!it->first.IsScalar()) {  // `~: 1`, `[a]: 1`, `? {a: 1}`: no key path names them
        throw InputError(fmt::format("{}{}: {}: a key that is {}; expected a name (key: value)",
                                     w.file, at(it->first.Mark()),
                                     path.empty() ? "(top level)" : path,
                                     it->first.IsNull() ? "null (~)" : describe(it->first)));
      }
      const std::string key = it->first.Scalar();
      const std::string sub = path.empty() ? key : path + "." + key;
      check_no_tag(it->first, sub, w, at(it->first.Mark()));
      if (key == "<<") {  // yaml-cpp reads a merge key as an ordinary key named "<<"
        throw InputError(fmt::format("{}{}: {}: a YAML merge key ('<<'), which this reader does "
                                     "not support; expected the keys written out (an alias of "
                                     "a whole block, `steel2: *steel`, works)",
                                     w.file, at(it->first.Mark()), sub));
      }
      if (!key.empty() && !seen.insert(key).second) {
        throw InputError(fmt::format("{}{}: {}: the key appears twice in its block; expected "
                                     "each key once (YAML)",
                                     w.file, at(it->first.Mark()), sub));
      }
      check_unique_keys(it->second, sub, w);
    }
  }
  w.ancestors.pop_back();
}

void apply_override(YAML::Node root, const Override& o, ParamContext& ctx) {
  const std::string& item = o.text;
  const std::string& from = o.origin;  // "--set", "--study-set", or a study file's line
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(
        fmt::format("{} '{}': expected PATH=VALUE, e.g. method.spacing=1e-4", from, item));
  }
  if (const std::size_t at = invalid_utf8_at(item); at != std::string::npos) {
    throw InputError(
        fmt::format("{}: byte {} of the argument (0x{:02X}) is not UTF-8; "
                    "expected UTF-8 text",
                    from, at + 1, static_cast<unsigned char>(item[at])));
  }
  const std::string path = item.substr(0, eq);
  const std::string value = item.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty())
      throw InputError(fmt::format("{} '{}': empty component in key path", from, item));
    parts.push_back(p);
  }
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{} '{}': value is not valid YAML: {}", from, item, e.msg));
  }
  if (!parsed.IsDefined() || parsed.IsNull()) parsed = YAML::Node(value);
  const std::string what = fmt::format("{} '{}'", from, item);  // (its lines are not the file's)
  KeyWalk walk{what, {}, 0, false};
  check_unique_keys(parsed, path, walk);  // tags, repeated and merge keys in the value too
  YAML::Node cur = root;
  std::string sofar;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    sofar += (i ? "." : "") + p;
    const bool last = i + 1 == parts.size();
    if (cur.IsSequence()) {
      std::size_t idx = 0;
      auto [ptr, ec] = std::from_chars(p.data(), p.data() + p.size(), idx);
      if (ec != std::errc() || ptr != p.data() + p.size() || idx >= cur.size()) {
        throw InputError(fmt::format("{} '{}': {} is a list of {} items; '{}' is not an index",
                                     from, item, sofar.substr(0, sofar.size() - p.size() - 1),
                                     cur.size(), p));
      }
      if (last) {
        cur[idx] = parsed;
      } else {
        YAML::Node next = cur[idx];
        cur.reset(next);
      }
      continue;
    }
    if (cur.IsScalar()) {
      throw InputError(fmt::format("{} '{}': {} is a value, not a block", from, item,
                                   sofar.substr(0, sofar.size() - p.size() - 1)));
    }
    if (last) {
      cur[p] = parsed;
    } else {
      const YAML::Node& cc = cur;
      if (!cc[p].IsDefined() || cc[p].IsNull()) cur[p] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[p];
      cur.reset(next);
    }
  }
  ctx.overridden[path] = from;
}

}  // namespace

Params load_scene_string(const std::string& text, const std::string& name,
                         const OverrideList& overrides, YamlDocument document) {
  const bool study = document == YamlDocument::study;
  auto ctx = std::make_shared<ParamContext>();
  ctx->file = name;
  if (looks_binary(text)) {
    throw InputError(fmt::format("{}: not a text file (binary content); expected a YAML {}",
                                 name, study ? "study" : "scene"));
  }
  if (const std::size_t at = invalid_utf8_at(text); at != std::string::npos) {
    const auto line =
        1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n');
    throw InputError(fmt::format("{}:{}: byte 0x{:02X} is not UTF-8; expected the {} file in "
                                 "UTF-8 text (re-save it as UTF-8)",
                                 name, line, static_cast<unsigned char>(text[at]),
                                 study ? "study" : "scene"));
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
    // A second document (after `---`) was ignored without a word (the contract audit of
    // 2026-12-17): a file is one scene or one study. (Not YAML::LoadAll: on some malformed
    // texts it loops, allocating, until bad_alloc; found by SceneRobustness.)
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentProbe probe;
    parser.HandleNextDocument(probe);
    probe = DocumentProbe{};
    if (parser.HandleNextDocument(probe) && probe.content) {
      throw InputError(fmt::format("{}:{}: a second YAML document; expected the file to hold "
                                   "one {} (remove the '---' line and what follows, or merge "
                                   "them)",
                                   name, probe.line, study ? "study" : "scene"));
    }
  } catch (const YAML::Exception& e) {
    const int line = e.mark.is_null() ? -1 : e.mark.line + 1;
    throw InputError(line > 0 ? fmt::format("{}:{}: YAML syntax error: {}", name, line, e.msg)
                              : fmt::format("{}: YAML syntax error: {}", name, e.msg));
  }
  if (!root.IsDefined() || root.IsNull()) {
    throw InputError(
        study ? fmt::format("{}: the study file is empty; expected a mapping with at least "
                            "'study' and 'kind'",
                            name)
              : fmt::format("{}: the scene is empty; expected a mapping with at least "
                            "'materials', 'bodies', 'end_time' or 'output.times', and "
                            "'method.spacing'",
                            name));  // (it had named 'output' as required; outside sweep 10)
  }
  if (!root.IsMap()) {
    throw InputError(fmt::format("{}: expected a mapping of keys at the top level, got {}", name,
                                 describe(root)));
  }
  KeyWalk walk{name, {}, 0};
  check_unique_keys(root, "", walk);
  for (const auto& o : overrides.items) {
    try {
      apply_override(root, o, *ctx);
    } catch (const InputError& e) {
      throw InputError(fmt::format("{} {}", name, e.what()));  // the scene it was applied to
    }
  }
  return Params(root, "", ctx);
}

Params load_scene_file(const std::string& file, const OverrideList& overrides,
                       YamlDocument document) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw InputError(fmt::format("{}: is a directory; expected a YAML {} file", file,
                                 document == YamlDocument::study ? "study" : "scene"));
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw InputError(fmt::format("{}: cannot open the {} file for reading", file,
                                 document == YamlDocument::study ? "study" : "scene"));
  }
  std::ostringstream buf;
  buf << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("{}: read error", file));
  return load_scene_string(buf.str(), file, overrides, document);
}

}  // namespace fctlab
