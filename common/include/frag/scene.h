#pragma once
// Scenes: one TOML file describes a whole study (geometry, materials, mesh,
// domain, boundaries, probes, and one section per later stage). The format,
// with every key, its unit and default, is docs/scene.md, generated from the
// key declarations below (scene_doc()) and checked by a test.
//
// Each key is declared once, in a SectionSpec, with its kind, dimension,
// default and help. Parsing is strict: an unknown key, a wrong type or unit,
// or a missing required key is a bad_input error naming the file and the key.
//
// Stages read their own section:
//   const frag::Section& s = scene.section("subgrid");
//   double kf = s.number("fracture_toughness");       // SI, default applied
// A stage adds keys to its section by editing the spec table of that section
// in common/src/scene_spec_<section>.cpp (one table per section).
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "frag/materials.h"
#include "frag/range.h"
#include "frag/units.h"
#include "frag/vocabulary.h"

namespace frag {

enum class KeyKind { number, integer, boolean, string, vector3, number_list, string_list };

// Every number of a number, integer, vector3 or number_list key (each
// component, each element, the default too) must be finite and within the
// key's declared range, in SI; parsing checks it once and the message names
// the file, the key and the range. docs/scene.md shows each range.
struct KeySpec {
  std::string key;
  KeyKind kind;
  units::Dim dim = units::Dim::none;  // for number, vector3, number_list
  std::string default_value;          // as it would be written in TOML; "" = required (unless optional)
  std::string help;
  bool optional = false;              // may be absent with no default (has() tells)
  std::vector<std::string> choices;   // for strings: the allowed values (empty = any)
  Range range = Range::finite();      // for number, integer, vector3, number_list (SI)

  KeySpec(std::string key_, KeyKind kind_, units::Dim dim_, std::string default_, std::string help_,
          bool optional_ = false, std::vector<std::string> choices_ = {}, Range range_ = Range::finite())
      : key(std::move(key_)), kind(kind_), dim(dim_), default_value(std::move(default_)), help(std::move(help_)),
        optional(optional_), choices(std::move(choices_)), range(range_) {}
  KeySpec(std::string key_, KeyKind kind_, units::Dim dim_, std::string default_, std::string help_, Range range_,
          bool optional_ = false)
      : KeySpec(std::move(key_), kind_, dim_, std::move(default_), std::move(help_), optional_, {}, range_) {}
  // The declared check of one value of this key: finite, in range, and whole for an integer key.
  void check(double v, const std::string& where) const;
};

struct SectionSpec {
  std::string name;          // "mesh", "part" (array of tables), ...
  std::string help;
  bool is_array = false;     // [[part]], [[probe]], [[boundary]]
  std::vector<KeySpec> keys;
};

// A command-line value for a declared key (an option that overrides it): a plain number is
// SI, else (for a key with a unit) a quantity such as "20 us"; it must pass the key's declared
// check (finite, in range, an integer that fits). A bad value is a usage error naming the option.
double option_number(const std::string& text, const KeySpec& key, const std::string& option);
long long option_integer(const std::string& text, const KeySpec& key, const std::string& option);
// A plain command-line number (no declared key) within `range`; usage error otherwise.
double option_number(const std::string& text, units::Dim dim, const Range& range, const std::string& option);
const KeySpec& key_spec(const std::string& section, const std::string& key);

// All declared sections, in documentation order.
const std::vector<SectionSpec>& scene_specs();
const SectionSpec& scene_spec(const std::string& section);
// The Markdown reference of the scene format (docs/scene.md).
std::string scene_doc();

// One section's values, resolved to SI with defaults applied.
class Section {
 public:
  Section() = default;
  Section(const SectionSpec* spec, std::string where) : spec_(spec), where_(std::move(where)) {}
  bool has(const std::string& key) const;  // given in the file, or has a default
  double number(const std::string& key) const;
  long long integer(const std::string& key) const;
  bool boolean(const std::string& key) const;
  const std::string& string(const std::string& key) const;
  std::array<double, 3> vector3(const std::string& key) const;
  const std::vector<double>& number_list(const std::string& key) const;
  const std::vector<std::string>& string_list(const std::string& key) const;
  const std::string& where() const { return where_; }  // "scene 'x.toml', [mesh]"
  // Each key's resolved value as text, for the run record.
  std::vector<std::pair<std::string, std::string>> resolved() const;

  // used by the parser
  struct Value {
    double num = 0;
    long long integer = 0;
    bool boolean = false;
    std::string str;
    std::vector<double> list;
    std::vector<std::string> strings;
    std::string text;  // as resolved, for the record
  };
  std::map<std::string, Value> values;

 private:
  const Value& get(const std::string& key, KeyKind kind) const;
  const SectionSpec* spec_ = nullptr;
  std::string where_;
};

// A cylinder part: hollow (inner_radius > 0) or solid (inner_radius == 0), coaxial with z.
struct Part {
  std::string name;
  std::string material;         // material name in the library
  double inner_radius = 0;      // m (0 = solid)
  double outer_radius = 0;      // m
  double z_min = 0, z_max = 0;  // m
  std::array<double, 3> velocity{0, 0, 0};  // initial velocity, m/s
  bool debris = true;           // counts as debris for fragfind (default: not for explosives)
};

struct Probe {
  std::string name;
  double z = 0;  // m: outer-surface ring at this axial position
};

struct Boundary {
  std::string kind;              // "symmetry" (bilateral) | "rigid_wall" (unilateral, friction) | "velocity"
  double friction = 0;           // rigid_wall: Coulomb coefficient
  std::array<double, 3> point{0, 0, 0};
  std::array<double, 3> normal{0, 0, 1};
  std::array<double, 3> velocity{0, 0, 0};  // for "velocity": prescribed on the nodes of the plane
};

class Scene {
 public:
  // Parses and validates; `source` names the file (or "embedded:<input>") in messages.
  static Scene parse(const std::string& text, const std::string& source);
  static Scene load(const std::string& path);  // bad_input if unreadable

  const std::string& text() const { return text_; }
  const std::string& source() const { return source_; }
  const std::string& name() const { return name_; }
  long long seed() const { return seed_; }

  const std::vector<Part>& parts() const { return parts_; }
  const std::vector<Probe>& probes() const { return probes_; }
  const std::vector<Boundary>& boundaries() const { return boundaries_; }
  MeshDomain domain() const { return domain_; }  // which domain is modelled (frag/vocabulary.h)
  double sector_angle() const { return sector_angle_; }  // rad; 2 pi for full 3D
  double section_z() const { return section_z_; }        // m, plane strain only
  const std::string& explosive_part() const { return explosive_part_; }  // "" if none
  std::array<double, 3> initiation_point() const { return initiation_point_; }

  const Section& section(const std::string& name) const;  // mesh, solver, fracture, fragfind, subgrid, stats
  // The tables of an array section ([[part]], [[probe]], [[boundary]]), in file order.
  const std::vector<Section>& sections(const std::string& name) const;
  const MaterialLibrary& materials() const { return materials_; }  // library with the scene's overrides

 private:
  std::string text_, source_, name_;
  long long seed_ = 0;
  std::vector<Part> parts_;
  std::vector<Probe> probes_;
  std::vector<Boundary> boundaries_;
  MeshDomain domain_ = MeshDomain::full3d;
  double sector_angle_ = 2 * units::pi;
  double section_z_ = 0;
  std::string explosive_part_;
  std::array<double, 3> initiation_point_{0, 0, 0};
  std::map<std::string, Section> sections_;
  std::map<std::string, std::vector<Section>> array_sections_;
  MaterialLibrary materials_;
};

// The keys in which two scenes differ, resolved (SI values, defaults
// applied: "60 us" and 6e-5 are the same end_time), each named as
// "[section] key", "[[part]] #2 key" (a table only one scene has: each of its
// keys) or "[materials.NAME] key" (the materials by their values, the
// library's and the scene's overrides; "[materials.NAME]": only one has it).
// In the order of the specs; empty when the scenes are equivalent.
std::vector<std::string> scene_differences(const Scene& a, const Scene& b);

// The scene for a stage: from `scene_path` when given, else the copy recorded in
// the input file's /provenance. `source_out` says which (for the run record).
Scene scene_for_stage(const std::string& scene_path, const std::string& input_path);

}  // namespace frag
