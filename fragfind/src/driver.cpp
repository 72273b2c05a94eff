// fragfind as a function: read the run, find the fragments at each asked
// time, write fragments.h5 (+ XDMF, CSV), print the summary. See driver.h.
#include "fragfind/driver.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>

#include "frag/error.h"
#include "frag/output.h"
#include "frag/progress.h"
#include "frag/scene.h"
#include "frag/units.h"
#include "fragfind/fragfind.h"

namespace frag::fragfind {
namespace {

std::string times_dir(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "times/%06zu", i);
  return buf;
}

// "none" | "all" | "above:N" -> minimum element count for the optimal box (-1 none).
long long parse_obb(const std::string& s, const std::string& where) {
  if (s == "none") return -1;
  if (s == "all") return 0;
  if (s.rfind("above:", 0) == 0) {
    try {
      std::size_t pos = 0;
      long long n = std::stoll(s.substr(6), &pos);
      if (pos == s.size() - 6 && n >= 0) return n;
    } catch (const std::exception&) {
    }
  }
  throw usage_error(where + ": '" + s + "': expected none, all or above:N (N elements, N >= 0)");
}

std::string xdmf_path_for(const std::string& out, const std::string& suffix) {
  return side_file_path(out, suffix, ".xdmf");
}

std::string file_name_only(const std::string& path) {
  auto p = path.find_last_of('/');
  return p == std::string::npos ? path : path.substr(p + 1);
}

}  // namespace

int run_fragfind(const Options& o, RunRecord rec) {
  // 1. Open the run: schema, mesh, the list of output times.
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  const auto t_start = Clock::now();
  double t_read = 0, t_find = 0;
  //    An Exodus II input (named .exo, .e, .ex2, .exoII): its blocks and variables (exodus.h).
  const bool exo = is_exodus_path(o.input);
  std::optional<h5::File> f;
  std::unique_ptr<ExodusReader> ex;
  Mesh run_mesh;
  std::vector<SnapshotInfo> list;
  if (exo) {
    if (!o.export_exodus.empty()) throw usage_error("--export-exodus: the input '" + o.input + "' is Exodus II already");
    ex = std::make_unique<ExodusReader>(o.input, o.exodus);
    list = ex->steps();
  } else {
    if (!o.steps.empty())
      throw usage_error("--step: for an Exodus II input only (named .exo, .e, .ex2 or .exoII); use --time for '" +
                        o.input + "'");
    f.emplace(h5::File::open_read(o.input));
    check_run_schema(*f);
    if (!f->has("mesh")) throw input_error(f->where("mesh") + ": missing (the run's mesh group)");
    run_mesh = read_mesh(f->open_group("mesh"));
    list = list_snapshots(*f);
  }
  const Mesh& mesh = exo ? ex->mesh() : run_mesh;
  if (list.empty()) throw input_error("file '" + o.input + "': /snapshots holds no output time");
  std::vector<std::size_t> ks;
  if (!o.steps.empty() && !o.times.empty()) throw usage_error("--step and --time: give one of them");
  for (auto st : o.steps) {
    if (st < 1 || st > static_cast<long long>(list.size()))
      throw input_error("Exodus II file '" + o.input + "': no time step " + std::to_string(st) + " (--step); it has " +
                        std::to_string(list.size()) + ", numbered from 1");
    ks.push_back(static_cast<std::size_t>(st - 1));
  }
  for (const auto& t : o.times)
    ks.push_back(find_snapshot(list, option_number(t, units::Dim::time, Range::non_negative(), "--time"), o.input));
  if (ks.empty()) ks.push_back(list.size() - 1);

  // 2. The scene (given, or recorded in the run) and the parameters: the
  //    command line over the scene's [fragfind] section over the defaults.
  std::optional<Scene> scene;
  if (!o.scene.empty()) {
    scene = Scene::load(o.scene);
  } else if (f && f->has("provenance")) {
    auto pg = f->open_group("provenance");
    if (pg.has_attr("scene_text") && !pg.attr_string("scene_text").empty())
      scene = Scene::parse(pg.attr_string("scene_text"), "embedded:" + o.input);
  }
  Params p;
  std::string connectivity = "face", obb = "none";
  double threshold = 1.0, lump = 0, crack_open = 1.0;
  if (scene) {
    const Section& s = scene->section("fragfind");
    connectivity = s.string("connectivity");
    threshold = s.number("damage_threshold");
    crack_open = s.number("crack_open");
    lump = s.number("lump_below");
    obb = s.string("obb");
    if (s.has("parts")) p.parts = s.string_list("parts");
    if (s.has("materials")) p.materials = s.string_list("materials");
    rec.scene_text = scene->text();
    rec.scene_source = scene->source();
  }
  auto num = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.17g", v);
    return std::string(b);
  };

  // Export: the snapshot, whole, as an Exodus II file; no fragments.
  if (!o.export_exodus.empty()) {
    if (ks.size() != 1) throw usage_error("--export-exodus: one output time per export (one --time)");
    rec.add_option("input", o.input);
    rec.add_option("time", num(list[ks[0]].time));
    rec.add_option("export_exodus", o.export_exodus);
    rec.add_input(o.input);
    AtomicOutput out(o.export_exodus, o.force, {o.input});
    SnapshotRequest all;
    all.required = {"nodes/position", "nodes/velocity", "elements/status"};
    const Snapshot snap = read_snapshot(*f, ks[0], mesh, all);
    write_exodus(out.temp_path(), mesh, snap, rec);
    out.commit();
    std::cout << "fragfind: wrote " << o.export_exodus << ": t = " << snap.time << " s (cycle " << snap.cycle << "), "
              << (snap.conn.empty() ? mesh.num_nodes() : snap.node_id.size()) << " nodes, " << mesh.num_elements()
              << " elements\n";
    return 0;
  }

  // A run with cracks along faces ([fracture] mode = "faces"): failed
  // elements stay in their fragments (the cracks are the split nodes), so
  // damage breaks nothing unless --damage-threshold asks for it.
  if (!exo && scene && scene->section("fracture").boolean("enabled") &&
      scene->section("fracture").string("mode") == "faces")
    threshold = std::numeric_limits<double>::infinity();
  if (!o.connectivity.empty()) connectivity = o.connectivity;
  if (o.damage_threshold) threshold = *o.damage_threshold;
  if (o.crack_open) crack_open = *o.crack_open;
  // Above 1 means nothing: a pair past delta_c carries no traction, and the
  // solver stops updating a spent pair's ratio (docs/formats.md, cracks/opening).
  if (!(crack_open > 0 && crack_open <= 1)) throw usage_error("--crack-open: expected a value in (0, 1]");
  p.crack_open = crack_open;
  if (!o.lump_below.empty()) lump = option_number(o.lump_below, key_spec("fragfind", "lump_below"), "--lump-below");
  if (!o.obb.empty()) obb = o.obb;
  if (!o.parts.empty()) p.parts = o.parts;
  if (!o.materials.empty()) p.materials = o.materials;
  p.connectivity = connectivity_from_string(connectivity);
  if (!(threshold > 0)) throw usage_error("--damage-threshold: " + std::to_string(threshold) + ": expected > 0");
  if (!(lump >= 0)) throw usage_error("--lump-below: expected a mass >= 0");
  p.damage_threshold = threshold;
  p.damage_required = o.damage_threshold.has_value() || threshold < 1.0;
  p.lump_below = lump;
  p.obb_min_elements = parse_obb(obb, "--obb");
  p.hulls = !o.no_hulls;
  const Selection sel = select_debris(mesh, p, o.input);
  MaterialTable mats = material_table(mesh, scene ? scene->materials() : MaterialLibrary::builtin());
  if (exo) {
    // A block (material) not in the library: its density is its mass over its volume; no sound speed.
    std::vector<double> m(mats.name.size(), 0.0), v(mats.name.size(), 0.0);
    for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
      m[static_cast<std::size_t>(mesh.material[e])] += mesh.mass[e];
      v[static_cast<std::size_t>(mesh.material[e])] += mesh.volume[e];
    }
    for (std::size_t i = 0; i < mats.name.size(); ++i)
      if (!(mats.density[i] > 0) && v[i] > 0) mats.density[i] = m[i] / v[i];
    if (p.damage_required && !ex->has_damage())
      throw input_error("Exodus II file '" + o.input + "': a damage threshold is asked for (--damage-threshold or "
                        "the scene's below 1) but the failure variable '" + o.exodus.damage +
                        "' (--exodus-damage) is not in the file");
  }
  for (std::size_t i = 0; i < mats.name.size(); ++i)
    if (sel.material[i] && !(mats.density[i] > 0))
      warn("material '" + mats.name[i] + "' is not in the materials library: its density and sound speed are NaN");

  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
    return s;
  };
  rec.add_option("input", o.input);
  {
    std::string ts;
    for (auto k : ks) {
      char b[32];
      std::snprintf(b, sizeof b, "%.17g", list[k].time);
      ts += (ts.empty() ? "" : ",") + std::string(b);
    }
    rec.add_option("times", ts);
  }
  rec.add_option("connectivity", connectivity);
  rec.add_option("crack_open", num(crack_open));
  rec.add_option("damage_threshold", num(threshold));
  rec.add_option("damage_required", p.damage_required ? "true" : "false");
  rec.add_option("lump_below", num(lump));
  rec.add_option("obb", obb);
  rec.add_option("hulls", p.hulls ? "true" : "false");
  rec.add_option("parts", join(p.parts));
  rec.add_option("materials", join(p.materials));
  rec.add_option("csv", o.csv);
  if (exo)
    for (const auto& [k, v] : ex->used()) rec.add_option(k, v);
  rec.add_input(o.input);
  info("fragfind options:\n" + rec.options_text());

  // 3. Claim the output (refused now if it exists without --force or is the input).
  AtomicOutput out(o.output, o.force, {o.input});
  for (const char* suffix : {"", "_particles"}) check_side_file(xdmf_path_for(o.output, suffix), o.output, o.force, {o.input});
  if (!o.csv.empty() && same_file(o.csv, o.input)) throw output_error("--csv '" + o.csv + "' is the input");
  if (!o.csv.empty() && !o.force && std::filesystem::exists(o.csv))
    throw output_error("--csv '" + o.csv + "' exists; use --force to overwrite it");

  // 4. The fragments at each time.
  SnapshotRequest req;
  req.required = {"nodes/position", "nodes/velocity", "elements/status"};
  if (p.damage_required) req.required.push_back("elements/damage");
  else req.optional.push_back("elements/damage");
  req.optional.push_back("particles");
  req.optional.push_back("elements/mass");  // an eroding run: the mass each element carries now
  req.read_all_present = false;
  std::vector<FragmentSet> sets;
  std::vector<std::vector<std::int64_t>> parent;
  Snapshot last;
  for (std::size_t i = 0; i < ks.size(); ++i) {
    auto t0 = Clock::now();
    Snapshot snap = exo ? ex->read_step(ks[i]) : read_snapshot(*f, ks[i], mesh, req);
    t_read += since(t0);
    t0 = Clock::now();
    FragmentSet s = find_fragments(mesh, snap, sel, p, mats, o.input);
    t_find += since(t0);
    s.snapshot = ks[i];
    parent.push_back(i ? parents(sets.back(), s) : std::vector<std::int64_t>(s.fragments.size(), -1));
    sets.push_back(std::move(s));
    if (i + 1 == ks.size()) last = std::move(snap);
  }

  const auto t_write0 = Clock::now();
  // 5. Write: schema, record, the last set at the root, each under /times when
  //    several, the geometry for the XDMF file.
  {
    auto g = h5::File::create(out.temp_path());
    write_fragments_schema(g);
    rec.write(g);
    write_fragment_set(g, sets.back());
    if (sets.size() > 1)
      for (std::size_t i = 0; i < sets.size(); ++i) {
        auto gt = g.create_group(times_dir(i));
        write_fragment_set(gt, sets[i]);
        gt.write<std::int64_t>("parent", parent[i], "index");
      }
    // A split mesh (cracks along faces) has its own nodes and connectivity.
    auto geo = g.create_group("geometry");
    geo.create_group("nodes").write_rows<double>("position", last.x, 3, "m");
    geo.create_group("elements").write_rows<std::int64_t>("connectivity", last.conn.empty() ? mesh.conn : last.conn,
                                                           static_cast<std::size_t>(mesh.npe()), "index");
    g.close();  // checked: a write that failed in the flush is an output error
  }

  // 6. Side files (XDMF beside the output, the CSV), written before anything is
  //    renamed: a failed write leaves none of the outputs.
  std::vector<std::unique_ptr<AtomicOutput>> sides;
  const auto side = [&](const std::string& path, const std::string& text) {
    sides.push_back(std::make_unique<AtomicOutput>(path, o.force, std::vector<std::string>{o.input},
                                                   AtomicOutput::Lock::no));
    write_file(sides.back()->temp_path(), text, path);
  };
  {
    const std::string h5name = file_name_only(o.output);
    XdmfGrid grid;
    grid.name = "fragments";
    grid.time = sets.back().time;
    grid.geometry_path = "/geometry/nodes/position";
    grid.topology_path = "/geometry/elements/connectivity";
    grid.num_nodes = last.x.size() / 3;
    grid.num_elements = mesh.num_elements();
    grid.type = mesh.type;
    grid.fields.push_back({"fragment", "/element_fragment", false, 1, "Int", 8});
    side(xdmf_path_for(o.output, ""), xdmf_text(h5name, {grid}));
    XdmfGrid pg;
    pg.name = "particles";
    pg.time = sets.back().time;
    pg.points = true;
    pg.geometry_path = "/particles/position";
    pg.num_nodes = pg.num_elements = sets.back().particles.size();
    pg.fields.push_back({"mass", "/particles/mass", true, 1, "Float", 8});
    pg.fields.push_back({"velocity", "/particles/velocity", true, 3, "Float", 8});
    if (pg.num_nodes > 0) side(xdmf_path_for(o.output, "_particles"), xdmf_text(h5name, {pg}));
  }
  if (!o.csv.empty()) side(o.csv, csv_text(sets.back()));
  out.commit();
  for (auto& s : sides) s->commit();
  {
    char note[160];
    std::snprintf(note, sizeof note, "fragfind: %.2f s in all: snapshots read %.2f s, fragments found %.2f s, output written %.2f s",
                  since(t_start), t_read, t_find, since(t_write0));
    info(note);
  }

  // 7. Summary on stdout.
  for (std::size_t i = 0; i < sets.size(); ++i) {
    std::cout << summary_text(sets[i]);
    if (i > 0) {
      // How the set changed: fragments of the previous time that split, and new ones.
      std::vector<int> children(sets[i - 1].fragments.size(), 0);
      long long orphans = 0;
      for (auto q : parent[i]) {
        if (q >= 0) ++children[static_cast<std::size_t>(q)];
        else ++orphans;
      }
      long long split = 0, gone = 0;
      for (int c : children) {
        if (c > 1) ++split;
        if (c == 0) ++gone;
      }
      std::cout << "since the previous time: " << sets[i - 1].fragments.size() << " -> " << sets[i].fragments.size()
                << " fragments; " << split << " split, " << gone << " no longer a fragment, " << orphans
                << " without a parent\n";
    }
    std::cout << '\n';
  }
  return 0;
}

}  // namespace frag::fragfind
