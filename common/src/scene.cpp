// Scenes: see frag/scene.h.
#include "frag/scene.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "frag/error.h"
#include "frag/h5.h"
#include "frag/record.h"
#include "scene_spec_detail.h"
#include "toml_util.h"

namespace frag {

// detail::toml_error_text, toml_number: toml_util.cpp (common_core).

namespace {

const char* kind_name(KeyKind k) {
  switch (k) {
    case KeyKind::number: return "number";
    case KeyKind::integer: return "integer";
    case KeyKind::boolean: return "boolean";
    case KeyKind::string: return "string";
    case KeyKind::vector3: return "array of 3 numbers";
    case KeyKind::number_list: return "array of numbers";
    case KeyKind::string_list: return "array of strings";
  }
  return "?";
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

Section::Value convert(const toml::node& n, const KeySpec& k, const std::string& where) {
  Section::Value v;
  switch (k.kind) {
    case KeyKind::number:
      v.num = detail::toml_number(n, k.dim, where);
      k.check(v.num, where);
      v.text = fmt(v.num);
      break;
    case KeyKind::integer: {
      auto i = n.value_exact<int64_t>();
      if (!i) throw input_error(where + ": expected an integer");
      k.check(static_cast<double>(*i), where);
      v.integer = *i;
      v.text = std::to_string(*i);
      break;
    }
    case KeyKind::boolean: {
      auto b = n.value_exact<bool>();
      if (!b) throw input_error(where + ": expected true or false");
      v.boolean = *b;
      v.text = *b ? "true" : "false";
      break;
    }
    case KeyKind::string: {
      auto s = n.value_exact<std::string>();
      if (!s) throw input_error(where + ": expected a string");
      if (!k.choices.empty() && std::find(k.choices.begin(), k.choices.end(), *s) == k.choices.end()) {
        std::string c;
        for (auto& x : k.choices) c += (c.empty() ? "" : ", ") + x;
        throw input_error(where + ": '" + *s + "' is not one of " + c);
      }
      v.str = *s;
      v.text = "\"" + *s + "\"";
      break;
    }
    case KeyKind::vector3:
    case KeyKind::number_list: {
      auto* a = n.as_array();
      if (!a) throw input_error(where + ": expected an " + std::string(kind_name(k.kind)));
      // A vector: 3 numbers, or 2 (in a 2D domain: resolve_vectors checks and pads it).
      if (k.kind == KeyKind::vector3 && a->size() != 3 && a->size() != 2)
        throw input_error(where + ": expected 3 numbers (2 or 3 in a 2D domain), found " + std::to_string(a->size()));
      v.text = "[";
      for (std::size_t i = 0; i < a->size(); ++i) {
        const std::string wi = where + "[" + std::to_string(i) + "]";
        v.list.push_back(detail::toml_number(*a->get(i), k.dim, wi));
        k.check(v.list.back(), wi);
        v.text += (i ? ", " : "") + fmt(v.list.back());
      }
      v.text += "]";
      break;
    }
    case KeyKind::string_list: {
      auto* a = n.as_array();
      if (!a) throw input_error(where + ": expected an array of strings");
      v.text = "[";
      for (std::size_t i = 0; i < a->size(); ++i) {
        auto s = a->get(i)->value_exact<std::string>();
        if (!s) throw input_error(where + "[" + std::to_string(i) + "]: expected a string");
        v.strings.push_back(*s);
        v.text += (i ? ", \"" : "\"") + *s + "\"";
      }
      v.text += "]";
      break;
    }
  }
  return v;
}

Section parse_section(const SectionSpec& spec, const toml::table* t, const std::string& where) {
  Section s(&spec, where);
  if (t) {
    for (auto&& [k, v] : *t) {
      std::string key(k.str());
      auto it = std::find_if(spec.keys.begin(), spec.keys.end(), [&](const KeySpec& ks) { return ks.key == key; });
      if (it == spec.keys.end()) {
        std::string known;
        for (auto& ks : spec.keys) known += (known.empty() ? "" : ", ") + ks.key;
        throw input_error(where + ": unknown key '" + key + "' (known: " + known + ")");
      }
    }
  }
  for (const auto& ks : spec.keys) {
    std::string w = where + ", key '" + ks.key + "'";
    const toml::node* n = t ? t->get(ks.key) : nullptr;
    if (n) {
      s.values[ks.key] = convert(*n, ks, w);
    } else if (!ks.default_value.empty()) {
      toml::table d = toml::parse("v = " + ks.default_value);
      s.values[ks.key] = convert(*d.get("v"), ks, w + " (default)");
    } else if (!ks.optional) {
      throw input_error(where + ": missing key '" + ks.key + "' (" + ks.help + ", " + kind_name(ks.kind) +
                        (ks.dim != units::Dim::none ? std::string(", ") + units::si_unit(ks.dim) : "") + ")");
    }
  }
  return s;
}

std::array<double, 3> to3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

// The one convention of every vector key (KeyKind::vector3) by domain
// (docs/scene.md, "Vectors"): in 3D (x, y, z), 3 numbers; in 2D the mesh's
// coordinates, (r, z) in axisymmetry and (x, y) in the plane-strain section,
// 2 numbers or 3 with the third 0. A vector that cannot mean anything in the
// domain is an input error naming the file and the key: a third component in
// 2D; a direction (a dimensionless vector: a normal) with no component in the
// model's plane; in axisymmetry a point (a length vector) at r < 0.
void resolve_vectors(Section& s, MeshDomain domain, const std::string& domain_name, const SectionSpec& spec) {
  const bool two_d = domain == MeshDomain::axisymmetric || domain == MeshDomain::plane_strain;
  const std::string coords = domain == MeshDomain::axisymmetric ? "(r, z)" : "(x, y)";
  for (const auto& ks : spec.keys) {
    if (ks.kind != KeyKind::vector3) continue;
    auto it = s.values.find(ks.key);
    if (it == s.values.end()) continue;
    auto& v = it->second.list;
    const std::string w = s.where() + ", key '" + ks.key + "'";
    const std::string in2d = " in a 2D scene ([domain] kind = \"" + domain_name + "\") a vector is " + coords +
                             ", the mesh's coordinates, written as 2 numbers or 3 with the third 0";
    if (!two_d) {
      if (v.size() != 3) throw input_error(w + ": expected 3 numbers (x, y, z), found " + std::to_string(v.size()));
      continue;
    }
    if (v.size() == 3 && v[2] != 0.0)
      throw input_error(w + ": third component " + fmt(v[2]) +
                        (ks.dim == units::Dim::none ? "" : std::string(" ") + units::si_unit(ks.dim)) + " has no meaning:" + in2d);
    v.resize(3, 0.0);
    if (ks.dim == units::Dim::none && v[0] == 0.0 && v[1] == 0.0)
      throw input_error(w + ": no component in the model's plane " + coords + ":" + in2d);
    if (ks.dim == units::Dim::length && domain == MeshDomain::axisymmetric && v[0] < 0)
      throw input_error(w + ": r = " + fmt(v[0]) + " m is below 0, outside the r-z half-plane:" + in2d);
    it->second.text = "[" + fmt(v[0]) + ", " + fmt(v[1]) + ", " + fmt(v[2]) + "]";
  }
}

}  // namespace

// ---- Declared checks

void KeySpec::check(double v, const std::string& where) const {
  Range r = range;
  if (kind == KeyKind::integer) {
    // Bounds as integers: never wider than what a long long (and the program's int) holds.
    if (!(r.min >= -9.2e18)) r.min = -9.2e18;
    if (!(r.max <= 9.2e18)) r.max = 9.2e18;
  }
  std::string w = where;
  if (dim != units::Dim::none && kind != KeyKind::integer) w += " (" + std::string(units::si_unit(dim)) + ")";
  r.check(v, w);
}

double option_number(const std::string& text, units::Dim dim, const Range& range, const std::string& option) {
  try {
    double v = 0;
    const char* b = text.c_str();
    char* end = nullptr;
    errno = 0;
    v = std::strtod(b, &end);
    bool plain = !text.empty() && end && *end == '\0' && !std::isspace(static_cast<unsigned char>(text[0]));
    if (!plain) v = units::parse_quantity(text, dim, "option " + option);
    range.check(v, "option " + option + " '" + text + "'" +
                       (dim != units::Dim::none ? " (" + std::string(units::si_unit(dim)) + ")" : ""));
    return v;
  } catch (const Error& e) {
    throw usage_error(e.what());
  }
}

double option_number(const std::string& text, const KeySpec& key, const std::string& option) {
  return option_number(text, key.dim, key.range, option + " (scene key '" + key.key + "')");
}

long long option_integer(const std::string& text, const KeySpec& key, const std::string& option) {
  const std::string w = "option " + option + " (scene key '" + key.key + "') '" + text + "'";
  const char* b = text.c_str();
  char* end = nullptr;
  errno = 0;
  long long v = std::strtoll(b, &end, 10);
  if (text.empty() || !end || *end != '\0' || std::isspace(static_cast<unsigned char>(text[0])))
    throw usage_error(w + ": not an integer");
  if (errno == ERANGE) throw usage_error(w + ": does not fit a 64-bit integer (allowed: " + key.range.text() + ")");
  try {
    key.check(static_cast<double>(v), w);
  } catch (const Error& e) {
    throw usage_error(e.what());
  }
  return v;
}

const KeySpec& key_spec(const std::string& section, const std::string& key) {
  const SectionSpec& s = scene_spec(section);
  for (const auto& k : s.keys)
    if (k.key == key) return k;
  throw Error(ExitCode::internal, "[" + section + "] has no declared key '" + key + "'");
}

// ---- Section accessors

bool Section::has(const std::string& key) const { return values.count(key) != 0; }

const Section::Value& Section::get(const std::string& key, KeyKind kind) const {
  if (!spec_) throw Error(ExitCode::internal, "section not parsed");
  auto ks = std::find_if(spec_->keys.begin(), spec_->keys.end(), [&](const KeySpec& k) { return k.key == key; });
  if (ks == spec_->keys.end())
    throw Error(ExitCode::internal, "[" + spec_->name + "] has no declared key '" + key + "'");
  if (ks->kind != kind) throw Error(ExitCode::internal, "[" + spec_->name + "] key '" + key + "' read as wrong kind");
  auto it = values.find(key);
  if (it == values.end()) throw input_error(where_ + ": missing key '" + key + "'");
  return it->second;
}
double Section::number(const std::string& k) const { return get(k, KeyKind::number).num; }
long long Section::integer(const std::string& k) const { return get(k, KeyKind::integer).integer; }
bool Section::boolean(const std::string& k) const { return get(k, KeyKind::boolean).boolean; }
const std::string& Section::string(const std::string& k) const { return get(k, KeyKind::string).str; }
std::array<double, 3> Section::vector3(const std::string& k) const { return to3(get(k, KeyKind::vector3).list); }
const std::vector<double>& Section::number_list(const std::string& k) const { return get(k, KeyKind::number_list).list; }
const std::vector<std::string>& Section::string_list(const std::string& k) const {
  return get(k, KeyKind::string_list).strings;
}
std::vector<std::pair<std::string, std::string>> Section::resolved() const {
  std::vector<std::pair<std::string, std::string>> out;
  if (!spec_) return out;
  for (auto& ks : spec_->keys) {
    auto it = values.find(ks.key);
    if (it != values.end()) out.emplace_back(spec_->name + "." + ks.key, it->second.text);
  }
  return out;
}

// ---- Specs and documentation

const std::vector<SectionSpec>& scene_specs() {
  static const std::vector<SectionSpec> specs = {
      detail::spec_scene(),  detail::spec_part(),    detail::spec_explosive(), detail::spec_mesh(),
      detail::spec_domain(), detail::spec_boundary(), detail::spec_probe(),     detail::spec_solver(),
      detail::spec_fracture(), detail::spec_fragfind(), detail::spec_subgrid(), detail::spec_stats(),
  };
  return specs;
}

const SectionSpec& scene_spec(const std::string& name) {
  for (auto& s : scene_specs())
    if (s.name == name) return s;
  throw Error(ExitCode::internal, "no scene section '" + name + "'");
}

std::string scene_doc() {
  std::ostringstream d;
  d << "# Scene format\n\n"
       "Generated from the key declarations in `common/src/scene_spec_*.cpp` by `mesher --scene-doc`;\n"
       "a test checks that this page matches them. Do not edit by hand.\n\n"
       "A scene is one TOML file. Unknown sections and keys are errors. A quantity is a plain\n"
       "number in SI units or a string with a unit, e.g. `outer_radius = \"57.15 mm\"`,\n"
       "`end_time = \"80 us\"`, `fracture_toughness = \"100 MPa m^1/2\"`; a unit of the wrong\n"
       "dimension is an error. Sections written `[[name]]` may appear several times.\n"
       "Materials come from the library `data/materials.toml` (see docs/materials.md); a scene\n"
       "changes any value with a table `[materials.NAME]` of `key = value` (SI numbers).\n"
       "Every number (each component of an array too, and the defaults) must be finite and within\n"
       "the key's range, given in SI units in the column *range*; anything else is an error naming\n"
       "the file, the key and the range.\n"
       "Each program reads its own section from the scene given with `--scene`, or, when none is\n"
       "given, from the copy embedded in its input's run record.\n\n"
       "**Vectors** (the keys of type *array of 3 numbers*: a part's `velocity`, the `initiation_point`,\n"
       "a boundary's `point`, `normal` and `velocity`) all follow one convention, set by `[domain] kind`.\n"
       "In 3D (`full3d`, `sector`) a vector is (x, y, z), three numbers, z along the axis. In 2D it is\n"
       "in the mesh's coordinates: (r, z) in `axisymmetric` (r the radius, z the axial position) and\n"
       "(x, y) in the `plane_strain` section, written as two numbers or three with the third 0; e.g.\n"
       "an axisymmetric part moving down the axis has `velocity = [0.0, -100.0]`, a wall below it\n"
       "`normal = [0.0, -1.0]`, and the charge lit on the axis at z = -88.9 mm has\n"
       "`initiation_point = [\"0 mm\", \"-88.9 mm\"]`. A vector that cannot mean anything in the domain\n"
       "is an error naming the file and the key: a non-zero third component in 2D (a 3D-style\n"
       "`[0, 0, -v]`), a normal with no component in the 2D plane, an axisymmetric point at r < 0.\n\n";
  for (auto& s : scene_specs()) {
    d << "## " << (s.is_array ? "[[" : "[") << s.name << (s.is_array ? "]]" : "]") << "\n\n" << s.help << "\n\n";
    d << "| key | type | unit | default | range | meaning |\n|---|---|---|---|---|---|\n";
    for (auto& k : s.keys) {
      std::string def = k.default_value.empty() ? (k.optional ? "(optional)" : "**required**") : "`" + k.default_value + "`";
      std::string help = k.help;
      if (!k.choices.empty()) {
        help += " (one of:";
        for (auto& c : k.choices) help += " `" + c + "`";
        help += ")";
      }
      std::string unit = (k.kind == KeyKind::number || k.kind == KeyKind::vector3 || k.kind == KeyKind::number_list)
                             ? units::si_unit(k.dim) : "";
      std::string range;
      if (k.kind == KeyKind::number || k.kind == KeyKind::integer || k.kind == KeyKind::vector3 ||
          k.kind == KeyKind::number_list)
        range = k.range.text();
      d << "| `" << k.key << "` | " << kind_name(k.kind) << " | " << unit << " | " << def << " | " << range << " | "
        << help << " |\n";
    }
    d << "\n";
  }
  return d.str();
}

// ---- Scene

const Section& Scene::section(const std::string& name) const {
  auto it = sections_.find(name);
  if (it == sections_.end()) throw Error(ExitCode::internal, "scene has no section '" + name + "'");
  return it->second;
}

namespace {
// A scene or materials file: a regular file (not a folder, FIFO or device) of at most 16 MiB,
// checked before anything is read.
constexpr std::uintmax_t kMaxTextFile = 16u << 20;
std::string read_text_file(const std::string& path, const std::string& what) {
  std::error_code ec;
  auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(st)) throw input_error(what + ": cannot read the file: no such file");
  if (!std::filesystem::is_regular_file(st))
    throw input_error(what + ": not a regular file (" +
                      (std::filesystem::is_directory(st) ? std::string("a folder") : std::string("a device, FIFO or socket")) +
                      ")");
  auto size = std::filesystem::file_size(path, ec);
  if (ec) throw input_error(what + ": cannot read the file");
  if (size > kMaxTextFile)
    throw input_error(what + ": " + std::to_string(size) + " bytes, above the limit of 16 MiB for a scene file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw input_error(what + ": cannot read the file");
  std::string text;
  text.resize(static_cast<std::size_t>(size));
  f.read(text.data(), static_cast<std::streamsize>(size));
  text.resize(static_cast<std::size_t>(f.gcount()));
  return text;
}
}  // namespace

Scene Scene::load(const std::string& path) { return parse(read_text_file(path, "scene '" + path + "'"), path); }

Scene Scene::parse(const std::string& text, const std::string& source) {
  Scene sc;
  sc.text_ = text;
  sc.source_ = source;
  const std::string W = "scene '" + source + "'";
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw input_error(W + ": " + detail::toml_error_text(e));
  }
  std::set<std::string> known = {"materials"};
  for (auto& s : scene_specs()) known.insert(s.name);
  for (auto&& [k, v] : root) {
    std::string key(k.str());
    if (!known.count(key)) {
      std::string list;
      for (auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw input_error(W + ": unknown section '" + key + "' (known: " + list + ")");
    }
  }
  // Single sections.
  for (auto& spec : scene_specs()) {
    if (spec.is_array) continue;
    const toml::node* n = root.get(spec.name);
    const toml::table* t = nullptr;
    if (n) {
      t = n->as_table();
      if (!t) throw input_error(W + ": '" + spec.name + "' must be a table [" + spec.name + "]");
    }
    if (!t && spec.name == "scene") throw input_error(W + ": missing section [scene]");
    sc.sections_[spec.name] = parse_section(spec, t, W + ", [" + spec.name + "]");
  }
  // Domain.
  const Section& d = sc.section("domain");
  const std::string& kind = d.string("kind");
  sc.domain_ = kind == "full3d" ? MeshDomain::full3d
               : kind == "sector" ? MeshDomain::sector3d
               : kind == "axisymmetric" ? MeshDomain::axisymmetric
                                        : MeshDomain::plane_strain;
  sc.sector_angle_ = 2 * units::pi;
  if (sc.domain_ == MeshDomain::sector3d || sc.domain_ == MeshDomain::plane_strain) {
    double a = d.number("sector_angle");
    double k = 2 * units::pi / a;
    if (!(a > 0) || std::fabs(k - std::round(k)) > 1e-6)
      throw input_error(d.where() + ", key 'sector_angle': " + fmt(a * 180 / units::pi) +
                        " deg is not 360/k degrees for an integer k");
    sc.sector_angle_ = 2 * units::pi / std::round(k);
  }
  if (sc.domain_ == MeshDomain::plane_strain) {
    if (!d.has("section_z")) throw input_error(d.where() + ": plane_strain needs 'section_z'");
    sc.section_z_ = d.number("section_z");
  }

  // Every vector key by the domain's convention (resolve_vectors).
  for (auto& spec : scene_specs())
    if (!spec.is_array) resolve_vectors(sc.sections_[spec.name], sc.domain_, d.string("kind"), spec);
  auto arrays = [&](const std::string& name) {
    std::vector<Section> out;
    const toml::node* n = root.get(name);
    if (!n) return out;
    auto* a = n->as_array();
    if (!a) throw input_error(W + ": '" + name + "' must be an array of tables [[" + name + "]]");
    for (std::size_t i = 0; i < a->size(); ++i) {
      auto* t = a->get(i)->as_table();
      if (!t) throw input_error(W + ": " + name + "[" + std::to_string(i) + "] must be a table");
      out.push_back(parse_section(scene_spec(name), t, W + ", [[" + name + "]] #" + std::to_string(i + 1)));
      resolve_vectors(out.back(), sc.domain_, sc.section("domain").string("kind"), scene_spec(name));
    }
    sc.array_sections_[name] = out;
    return out;
  };

  const Section& s = sc.section("scene");
  sc.name_ = s.string("name");
  sc.seed_ = s.integer("seed");

  // Materials: the library, then the scene's overrides.
  const std::string& mf = s.string("materials_file");
  if (mf.empty()) {
    sc.materials_ = MaterialLibrary::builtin();
  } else {
    std::filesystem::path p(mf);
    if (p.is_relative() && source.rfind("embedded:", 0) != 0) p = std::filesystem::path(source).parent_path() / p;
    sc.materials_ = MaterialLibrary::parse(
        read_text_file(p.string(), W + ", [scene] materials_file '" + p.string() + "'"), p.string());
  }
  if (auto* mt = root.get("materials")) {
    auto* t = mt->as_table();
    if (!t) throw input_error(W + ": 'materials' must be tables [materials.NAME]");
    for (auto&& [k, v] : *t) {
      std::string name(k.str());
      auto* mtab = v.as_table();
      if (!mtab) throw input_error(W + ", [materials." + name + "]: must be a table of key = value");
      if (!sc.materials_.has(name))
        throw input_error(W + ", [materials." + name + "]: " + "unknown material '" + name + "'");
      detail::apply_material_overrides(sc.materials_, name, *mtab, W + ", [materials." + name + "]");
    }
  }

  // Parts.
  auto part_secs = arrays("part");
  std::set<std::string> part_names;
  for (std::size_t i = 0; i < part_secs.size(); ++i) {
    const auto& ps = part_secs[i];
    Part p;
    p.name = ps.string("name");
    std::string pw = ps.where();
    if (!part_names.insert(p.name).second) throw input_error(pw + ": duplicate part name '" + p.name + "'");
    p.material = ps.string("material");
    if (!sc.materials_.has(p.material)) {
      try {
        sc.materials_.get(p.material);
      } catch (const Error& e) {
        throw input_error(pw + ", key 'material': " + e.what());
      }
    }
    p.inner_radius = ps.number("inner_radius");
    p.outer_radius = ps.number("outer_radius");
    p.z_min = ps.number("z_min");
    p.z_max = ps.number("z_max");
    p.velocity = ps.vector3("velocity");
    bool explosive = sc.materials_.get(p.material).is_explosive();
    p.debris = ps.has("debris") ? ps.boolean("debris") : !explosive;
    if (!(p.inner_radius < p.outer_radius))
      throw input_error(pw + ": inner_radius (" + fmt(p.inner_radius) + " m) must be below outer_radius (" +
                        fmt(p.outer_radius) + " m)");
    if (!(p.z_min < p.z_max))
      throw input_error(pw + ": z_min (" + fmt(p.z_min) + " m) must be below z_max (" + fmt(p.z_max) + " m)");
    sc.parts_.push_back(p);
  }
  if (sc.parts_.empty()) throw input_error(W + ": no [[part]]: a scene needs at least one part");
  // Parts may not overlap.
  for (std::size_t i = 0; i < sc.parts_.size(); ++i)
    for (std::size_t j = i + 1; j < sc.parts_.size(); ++j) {
      const Part &a = sc.parts_[i], &b = sc.parts_[j];
      double eps = 1e-12;
      bool zr = a.z_min < b.z_max - eps && b.z_min < a.z_max - eps;
      bool rr = a.inner_radius < b.outer_radius - eps && b.inner_radius < a.outer_radius - eps;
      if (zr && rr) throw input_error(W + ": parts '" + a.name + "' and '" + b.name + "' overlap");
    }

  // Explosive.
  const Section& ex = sc.section("explosive");
  std::vector<std::string> charges;
  for (auto& p : sc.parts_)
    if (sc.materials_.get(p.material).is_explosive()) charges.push_back(p.name);
  if (ex.has("part")) {
    sc.explosive_part_ = ex.string("part");
    if (!part_names.count(sc.explosive_part_))
      throw input_error(ex.where() + ", key 'part': no part named '" + sc.explosive_part_ + "'");
  } else if (charges.size() == 1) {
    sc.explosive_part_ = charges[0];
  } else if (charges.size() > 1) {
    throw input_error(ex.where() + ": several parts are explosive; name the one that detonates with 'part'");
  }
  if (!sc.explosive_part_.empty()) {
    const Part* c = nullptr;
    for (auto& p : sc.parts_)
      if (p.name == sc.explosive_part_) c = &p;
    // Default: on the axis at the charge's z_min face, in the domain's coordinates
    // (2D: (r, z) = (0, z_min) in axisymmetry, (x, y) = (0, 0) in the section).
    const std::array<double, 3> on_axis = sc.domain_ == MeshDomain::axisymmetric ? std::array<double, 3>{0, c->z_min, 0}
                                          : sc.domain_ == MeshDomain::plane_strain ? std::array<double, 3>{0, 0, 0}
                                                                                   : std::array<double, 3>{0, 0, c->z_min};
    sc.initiation_point_ = ex.has("initiation_point") ? ex.vector3("initiation_point") : on_axis;
  }

  // Boundaries and probes.
  for (auto& bs : arrays("boundary")) {
    Boundary b;
    b.kind = bs.string("kind");
    b.point = bs.vector3("point");
    b.normal = bs.vector3("normal");
    b.velocity = bs.vector3("velocity");
    b.friction = bs.number("friction");
    if (b.friction > 0 && b.kind != "rigid_wall")
      throw input_error(bs.where() + ", key 'friction': only a rigid_wall has friction (this boundary is " + b.kind + ")");
    double n = std::sqrt(b.normal[0] * b.normal[0] + b.normal[1] * b.normal[1] + b.normal[2] * b.normal[2]);
    if (!(n > 0)) throw input_error(bs.where() + ", key 'normal': must not be zero");
    for (auto& c : b.normal) c /= n;
    sc.boundaries_.push_back(b);
  }
  std::set<std::string> probe_names;
  for (auto& ps : arrays("probe")) {
    Probe p;
    p.name = ps.string("name");
    p.z = ps.number("z");
    if (!probe_names.insert(p.name).second) throw input_error(ps.where() + ": duplicate probe name '" + p.name + "'");
    sc.probes_.push_back(p);
  }
  return sc;
}

const std::vector<Section>& Scene::sections(const std::string& name) const {
  static const std::vector<Section> none;
  auto it = array_sections_.find(name);
  return it == array_sections_.end() ? none : it->second;
}

std::vector<std::string> scene_differences(const Scene& a, const Scene& b) {
  std::vector<std::string> out;
  auto keys = [&](const SectionSpec& spec, const Section* x, const Section* y, const std::string& label) {
    for (const auto& ks : spec.keys) {
      const auto ix = x ? x->values.find(ks.key) : std::map<std::string, Section::Value>::const_iterator{};
      const auto iy = y ? y->values.find(ks.key) : std::map<std::string, Section::Value>::const_iterator{};
      const bool hx = x && ix != x->values.end(), hy = y && iy != y->values.end();
      if (hx != hy || (hx && ix->second.text != iy->second.text)) out.push_back(label + " " + ks.key);
    }
  };
  for (const auto& spec : scene_specs()) {
    if (!spec.is_array) {
      keys(spec, &a.section(spec.name), &b.section(spec.name), "[" + spec.name + "]");
      continue;
    }
    const auto &xa = a.sections(spec.name), &xb = b.sections(spec.name);
    for (std::size_t i = 0; i < std::max(xa.size(), xb.size()); ++i)
      keys(spec, i < xa.size() ? &xa[i] : nullptr, i < xb.size() ? &xb[i] : nullptr,
           "[[" + spec.name + "]] #" + std::to_string(i + 1));
  }
  // Materials by their values (the library with the scene's overrides), so
  // that an override and a changed materials_file are both seen.
  std::set<std::string> names;
  for (const auto& n : a.materials().names()) names.insert(n);
  for (const auto& n : b.materials().names()) names.insert(n);
  for (const auto& n : names) {
    const std::string label = "[materials." + n + "]";
    if (!a.materials().has(n) || !b.materials().has(n)) {
      out.push_back(label);
      continue;
    }
    const auto va = material_values(a.materials().get(n)), vb = material_values(b.materials().get(n));
    for (std::size_t i = 0; i < va.size(); ++i)
      if (va[i].second != vb[i].second) out.push_back(label + " " + va[i].first);
  }
  return out;
}

Scene scene_for_stage(const std::string& scene_path, const std::string& input_path) {
  if (!scene_path.empty()) return Scene::load(scene_path);
  auto f = h5::File::open_read(input_path);
  return Scene::parse(recorded_scene_text(f), "embedded:" + input_path);
}

}  // namespace frag
