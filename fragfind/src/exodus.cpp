// Exodus II in and out of fragfind (libexodusii): see fragfind/exodus.h and
// docs/formats.md, "Exodus II".
#include "fragfind/exodus.h"

#include <exodusII.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>

#include "frag/buildinfo.h"
#include "frag/error.h"

namespace frag::fragfind {
namespace {

constexpr int kNameLen = 255;  // names read and written up to this length

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const char* s) {
  std::string r(s);
  while (!r.empty() && (r.back() == ' ' || r.back() == '\0')) r.pop_back();
  return r;
}

// Names of the variables of one kind (EX_NODAL, EX_ELEM_BLOCK).
std::vector<std::string> variable_names(int id, ex_entity_type type) {
  int n = 0;
  if (ex_get_variable_param(id, type, &n) < 0 || n <= 0) return {};
  std::vector<std::vector<char>> buf(static_cast<std::size_t>(n), std::vector<char>(kNameLen + 1, '\0'));
  std::vector<char*> ptr;
  for (auto& b : buf) ptr.push_back(b.data());
  if (ex_get_variable_names(id, type, n, ptr.data()) < 0) return {};
  std::vector<std::string> out;
  for (auto& b : buf) out.push_back(trim(b.data()));
  return out;
}

// 1-based index of `name` (case-insensitive) among `names`, 0 if absent.
int find_name(const std::vector<std::string>& names, const std::string& name) {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (lower(names[i]) == lower(name)) return static_cast<int>(i) + 1;
  return 0;
}

std::string join(const std::vector<std::string>& v) {
  if (v.empty()) return "none";
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s;
}

// The element fields of a snapshot written as element variables (besides MASS, STATUS).
struct ElemVar {
  const char* name;
  std::vector<double> Snapshot::*member;
};
const ElemVar kElemVars[] = {
    {"DAMAGE", &Snapshot::damage},           {"FRACTURE_FACTOR", &Snapshot::fracture_factor},
    {"DENSITY", &Snapshot::density},         {"PRESSURE", &Snapshot::pressure},
    {"VON_MISES", &Snapshot::von_mises},     {"EPS_P", &Snapshot::eps_p},
    {"EPS_P_RATE", &Snapshot::eps_p_rate},   {"TEMPERATURE", &Snapshot::temperature},
    {"BURN_FRACTION", &Snapshot::burn_fraction}, {"INTERNAL_ENERGY", &Snapshot::internal_energy},
};

}  // namespace

bool is_exodus_path(const std::string& path) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  return ext == ".exo" || ext == ".e" || ext == ".ex2" || ext == ".exoii";
}

// ---- reading ------------------------------------------------------------------

std::string ExodusReader::where(const std::string& what) const { return "Exodus II file '" + path_ + "': " + what; }

ExodusReader::ExodusReader(const std::string& path, const ExodusNames& names) : path_(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw input_error(where("does not exist or is not a file"));
  ex_opts(0);  // no messages from the library: ours name the file and the variable
  int comp_ws = 8, io_ws = 0;
  float version = 0;
  id_ = ex_open(path.c_str(), EX_READ | EX_ALL_INT64_API, &comp_ws, &io_ws, &version);
  if (id_ < 0) throw input_error(where("cannot be read as Exodus II (netCDF) by libexodus"));
  ex_set_max_name_length(id_, kNameLen);

  // 1. Sizes, coordinates, id maps.
  char title[MAX_LINE_LENGTH + 1] = {0};
  int64_t dim = 0, nn = 0, ne = 0, nblk = 0, nns = 0, nss = 0;
  if (ex_get_init(id_, title, &dim, &nn, &ne, &nblk, &nns, &nss) < 0) throw input_error(where("no header (ex_get_init)"));
  if (dim != 2 && dim != 3) throw input_error(where("num_dim is " + std::to_string(dim) + ", expected 2 or 3"));
  if (nn <= 0 || ne <= 0 || nblk <= 0) throw input_error(where("no nodes, elements or element blocks"));
  dim_ = static_cast<int>(dim);
  std::vector<double> c[3];
  for (int d = 0; d < 3; ++d) c[d].assign(static_cast<std::size_t>(nn), 0.0);
  // Reads are checked against 0 (no error): libexodus answers a missing variable with a warning (1).
  if (ex_get_coord(id_, c[0].data(), c[1].data(), dim_ == 3 ? c[2].data() : nullptr) != 0)
    throw input_error(where("cannot read the nodal coordinates"));
  mesh_.x.resize(3 * static_cast<std::size_t>(nn));
  for (std::size_t n = 0; n < static_cast<std::size_t>(nn); ++n)
    for (int d = 0; d < 3; ++d) mesh_.x[3 * n + d] = c[d][n];
  std::vector<int64_t> node_map(static_cast<std::size_t>(nn)), elem_map(static_cast<std::size_t>(ne));
  if (ex_get_id_map(id_, EX_NODE_MAP, node_map.data()) < 0 || ex_get_id_map(id_, EX_ELEM_MAP, elem_map.data()) < 0)
    throw input_error(where("cannot read the node or element id map"));
  // Ids: Exodus II's (1-based) less one, 0-based as everywhere in the project.
  for (auto i : node_map) mesh_.node_id.push_back(i - 1);

  // 2. Element blocks: one element type, each block a part and a material.
  std::vector<int64_t> ids(static_cast<std::size_t>(nblk));
  if (ex_get_ids(id_, EX_ELEM_BLOCK, ids.data()) < 0) throw input_error(where("cannot read the element block ids"));
  // The DEBRIS block property (written by fragfind's export): which blocks are debris by default.
  std::vector<int64_t> debris(static_cast<std::size_t>(nblk), 1);
  {
    const int np = ex_get_num_props(id_, EX_ELEM_BLOCK);
    std::vector<std::vector<char>> buf(static_cast<std::size_t>(std::max(np, 0)), std::vector<char>(kNameLen + 1, 0));
    std::vector<char*> ptr;
    for (auto& b : buf) ptr.push_back(b.data());
    if (np > 0 && ex_get_prop_names(id_, EX_ELEM_BLOCK, ptr.data()) >= 0)
      for (auto& b : buf)
        if (lower(trim(b.data())) == "debris") {
          const std::string pname = trim(b.data());
          for (std::size_t i = 0; i < ids.size(); ++i)
            if (ex_get_prop(id_, EX_ELEM_BLOCK, ids[i], pname.c_str(), &debris[i]) < 0)
              throw input_error(where("cannot read property " + pname + " of element block " + std::to_string(ids[i])));
        }
  }
  int npe = 0;
  for (std::size_t b = 0; b < ids.size(); ++b) {
    char type[MAX_STR_LENGTH + 1] = {0};
    int64_t n = 0, nodes = 0, edges = 0, faces = 0, attrs = 0;
    const std::string blk = "element block " + std::to_string(ids[b]);
    if (ex_get_block(id_, EX_ELEM_BLOCK, ids[b], type, &n, &nodes, &edges, &faces, &attrs) < 0)
      throw input_error(where("cannot read " + blk));
    const std::string t = lower(trim(type));
    ElementType et;
    if ((t == "hex8" || t == "hex" || t == "hexahedron") && nodes == 8) et = ElementType::hex8;
    else if ((t == "quad4" || t == "quad") && nodes == 4) et = ElementType::quad4;
    else
      throw input_error(where(blk + " has elements of type '" + trim(type) + "' with " + std::to_string(nodes) +
                              " nodes; fragfind reads HEX8 and QUAD4"));
    if (npe == 0) {
      npe = static_cast<int>(nodes);
      mesh_.type = et;
    } else if (et != mesh_.type) {
      throw input_error(where(blk + " is " + trim(type) + " but an earlier block is " + to_string(mesh_.type) +
                              ": one element type per file"));
    }
    std::vector<int64_t> conn(static_cast<std::size_t>(n * nodes));
    if (n > 0 && ex_get_conn(id_, EX_ELEM_BLOCK, ids[b], conn.data(), nullptr, nullptr) != 0)
      throw input_error(where("cannot read the connectivity of " + blk));
    for (auto k : conn) {
      if (k < 1 || k > nn)
        throw input_error(where(blk + ": node " + std::to_string(k) + " outside 1.." + std::to_string(nn)));
      mesh_.conn.push_back(k - 1);
    }
    char name[kNameLen + 1] = {0};
    std::string bname = ex_get_name(id_, EX_ELEM_BLOCK, ids[b], name) >= 0 ? trim(name) : "";
    if (bname.empty()) bname = "block_" + std::to_string(ids[b]);
    PartInfo p;
    p.name = bname;
    p.material = bname;
    p.debris = debris[b] != 0;
    mesh_.parts.push_back(p);
    mesh_.materials.push_back(bname);
    for (int64_t e = 0; e < n; ++e) {
      mesh_.part.push_back(static_cast<std::int32_t>(b));
      mesh_.material.push_back(static_cast<std::int32_t>(b));
    }
    block_ids_.push_back(ids[b]);
    block_sizes_.push_back(n);
  }
  if (mesh_.part.size() != static_cast<std::size_t>(ne))
    throw input_error(where("the blocks hold " + std::to_string(mesh_.part.size()) + " elements, num_elem is " +
                            std::to_string(ne)));
  for (auto i : elem_map) mesh_.elem_id.push_back(i - 1);
  mesh_.domain = mesh_.type == ElementType::hex8 ? MeshDomain::full3d : MeshDomain::plane_strain;
  mesh_.sector_angle = 2 * 3.14159265358979323846;

  // 3. Time steps.
  const int64_t nt = ex_inquire_int(id_, EX_INQ_TIME);
  if (nt <= 0) throw input_error(where("no time step (results are needed: velocities, failure)"));
  std::vector<double> times(static_cast<std::size_t>(nt));
  if (ex_get_all_times(id_, times.data()) != 0) throw input_error(where("cannot read the time values"));
  for (std::size_t k = 0; k < times.size(); ++k) steps_.push_back({k, times[k], static_cast<long long>(k) + 1});

  // 4. Variables: which are there, by name.
  nvar_names_ = variable_names(id_, EX_NODAL);
  evar_names_ = variable_names(id_, EX_ELEM_BLOCK);
  const auto& nvars = nvar_names_;
  const auto& evars = evar_names_;
  auto pick = [&](const std::vector<std::string>& have, const std::string& name, bool given, const char* what,
                  const char* option) {
    const int i = find_name(have, name);
    if (i == 0 && given)
      throw input_error(where(std::string(what) + " variable '" + name + "' (" + option + ") is not in the file; its " +
                              what + " variables are " + join(have)));
    if (i > 0) used_.emplace_back(option + 2, have[static_cast<std::size_t>(i - 1)]);
    return i > 0 ? i : -1;
  };
  damage_ = pick(evars, names.damage, names.damage_given, "element", "--exodus-damage");
  status_ = pick(evars, names.status, names.status_given, "element", "--exodus-status");
  mass_ = pick(evars, names.mass, names.mass_given, "element", "--exodus-mass");
  density_ = pick(evars, names.density, names.density_given, "element", "--exodus-density");
  // Displacements: all components or none (any of them in the file, or named, asks for all).
  bool any_disp = names.displacement_given;
  for (int d = 0; d < dim_; ++d) any_disp = any_disp || find_name(nvars, names.displacement[d]) > 0;
  for (int d = 0; d < dim_; ++d) {
    vel_[d] = pick(nvars, names.velocity[d], true, "nodal", "--exodus-velocity");
    if (any_disp) disp_[d] = pick(nvars, names.displacement[d], true, "nodal", "--exodus-displacement");
  }
  if (damage_ < 0 && status_ < 0)
    throw input_error(where("neither the failure variable '" + names.damage + "' (--exodus-damage) nor the status "
                            "variable '" + names.status + "' (--exodus-status) is in the file; its element variables are " +
                            join(evars)));
  if (mass_ < 0 && density_ < 0)
    throw input_error(where("neither the element mass '" + names.mass + "' (--exodus-mass) nor the density '" +
                            names.density + "' (--exodus-density) is in the file; its element variables are " +
                            join(evars)));
  // Every element variable used must be defined on every block (the truth table).
  if (!evars.empty()) {
    std::vector<int> tab(static_cast<std::size_t>(nblk) * evars.size(), 1);
    if (ex_get_truth_table(id_, EX_ELEM_BLOCK, static_cast<int>(nblk), static_cast<int>(evars.size()), tab.data()) < 0)
      throw input_error(where("cannot read the element variable truth table"));
    for (int v : {damage_, status_, mass_ < 0 ? density_ : mass_}) {
      if (v < 0) continue;
      for (std::size_t b = 0; b < ids.size(); ++b)
        if (!tab[b * evars.size() + static_cast<std::size_t>(v - 1)])
          throw input_error(where("element variable '" + evars[static_cast<std::size_t>(v - 1)] +
                                  "' is not defined on element block " + std::to_string(ids[b]) + " (" +
                                  mesh_.parts[b].name + ")"));
    }
  }

  // 5. Masses and volumes at the first time step.
  const Snapshot s0 = read_step(0);
  const std::size_t nel = static_cast<std::size_t>(ne);
  mesh_.volume.resize(nel);
  for (std::size_t e = 0; e < nel; ++e) {
    double xyz[24];
    for (int k = 0; k < npe; ++k)
      for (int d = 0; d < 3; ++d) xyz[3 * k + d] = s0.x[3 * static_cast<std::size_t>(mesh_.conn[e * npe + k]) + d];
    mesh_.volume[e] = element_volume(mesh_.type, mesh_.domain, xyz);
    if (!(mesh_.volume[e] > 0))
      throw input_error(where("element " + std::to_string(mesh_.elem_id[e]) + " (" + mesh_.parts[mesh_.part[e]].name +
                              ") has volume " + std::to_string(mesh_.volume[e]) +
                              " at the first time step: expected > 0 (node order as Exodus II's HEX8/QUAD4)"));
  }
  if (mass_ > 0) {
    mesh_.mass = element_var(mass_, 1);
  } else {
    mesh_.mass = element_var(density_, 1);
    for (std::size_t e = 0; e < nel; ++e) mesh_.mass[e] *= mesh_.volume[e];
  }
  const std::string mass_name = mass_ > 0 ? evars[static_cast<std::size_t>(mass_ - 1)]
                                          : evars[static_cast<std::size_t>(density_ - 1)] + " x volume";
  for (std::size_t e = 0; e < nel; ++e)
    if (!(mesh_.mass[e] > 0) || !std::isfinite(mesh_.mass[e]))
      throw input_error(where("element " + std::to_string(mesh_.elem_id[e]) + ": mass (" + mass_name + ") is " +
                              std::to_string(mesh_.mass[e]) + " at the first time step, expected > 0"));
  used_.emplace_back("exodus-mass-from", mass_name);
}

ExodusReader::~ExodusReader() {
  if (id_ >= 0) ex_close(id_);
}

std::vector<double> ExodusReader::element_var(int var, int step) const {
  std::vector<double> out(mesh_.part.size());
  std::size_t at = 0;
  for (std::size_t b = 0; b < block_ids_.size(); ++b) {
    if (block_sizes_[b] > 0 &&
        ex_get_var(id_, step, EX_ELEM_BLOCK, var, block_ids_[b], block_sizes_[b], out.data() + at) != 0)
      throw input_error(where("cannot read element variable '" + evar_names_.at(static_cast<std::size_t>(var - 1)) + "' of block " +
                              std::to_string(block_ids_[b]) + " at time step " + std::to_string(step)));
    at += static_cast<std::size_t>(block_sizes_[b]);
  }
  return out;
}

std::vector<double> ExodusReader::nodal_var(int var, int step) const {
  std::vector<double> out(mesh_.num_nodes());
  if (ex_get_nodal_var(id_, step, var, static_cast<int64_t>(out.size()), out.data()) != 0)
    throw input_error(where("cannot read nodal variable '" + nvar_names_.at(static_cast<std::size_t>(var - 1)) + "' at time step " +
                            std::to_string(step)));
  return out;
}

Snapshot ExodusReader::read_step(std::size_t k) const {
  if (k >= steps_.size())
    throw input_error(where("no time step " + std::to_string(k + 1) + "; it has " + std::to_string(steps_.size())));
  const int step = static_cast<int>(k) + 1;
  Snapshot s;
  s.time = steps_[k].time;
  s.cycle = steps_[k].cycle;
  const std::size_t nn = mesh_.num_nodes(), ne = mesh_.part.size();
  s.x = mesh_.x;
  s.v.assign(3 * nn, 0.0);
  for (int d = 0; d < dim_; ++d) {
    const auto v = nodal_var(vel_[d], step);
    for (std::size_t n = 0; n < nn; ++n) s.v[3 * n + d] = v[n];
    if (disp_[d] > 0) {
      const auto u = nodal_var(disp_[d], step);
      for (std::size_t n = 0; n < nn; ++n) s.x[3 * n + d] += u[n];
    }
  }
  s.status.assign(ne, 0);
  if (status_ > 0) {
    const auto st = element_var(status_, step);
    for (std::size_t e = 0; e < ne; ++e) s.status[e] = st[e] != 0 ? 1 : 0;
  }
  if (damage_ > 0) s.damage = element_var(damage_, step);
  s.has_particles = false;
  return s;
}

// ---- writing ------------------------------------------------------------------

void write_exodus(const std::string& path, const Mesh& mesh, const Snapshot& snap, const RunRecord& rec) {
  auto fail = [&](const std::string& what) {
    return output_error("cannot write Exodus II file '" + path + "': " + what);
  };
  const int npe = mesh.npe();
  const int dim = mesh.type == ElementType::hex8 ? 3 : 2;
  const std::size_t ne = mesh.num_elements();
  const bool split = !snap.conn.empty();
  const std::vector<std::int64_t>& conn = split ? snap.conn : mesh.conn;
  const std::vector<std::int64_t>& node_id = split ? snap.node_id : mesh.node_id;
  const std::size_t nn = node_id.size();
  // Initial positions of the snapshot's nodes: a copy made by a crack sits where its original was.
  std::vector<double> x0(3 * nn, 0.0);
  if (split) {
    std::vector<std::uint8_t> done(nn, 0);
    for (std::size_t k = 0; k < conn.size(); ++k) {
      const auto c = static_cast<std::size_t>(conn[k]);
      if (done[c]) continue;
      done[c] = 1;
      for (int d = 0; d < 3; ++d) x0[3 * c + d] = mesh.x[3 * static_cast<std::size_t>(mesh.conn[k]) + d];
    }
  } else {
    x0 = mesh.x;
  }
  // Blocks: the parts with elements, in part order; elements in mesh order within a block.
  std::vector<std::vector<std::size_t>> blocks(mesh.parts.size());
  for (std::size_t e = 0; e < ne; ++e) blocks[static_cast<std::size_t>(mesh.part[e])].push_back(e);
  std::vector<std::size_t> used;
  for (std::size_t p = 0; p < blocks.size(); ++p)
    if (!blocks[p].empty()) used.push_back(p);

  ex_opts(0);
  int comp_ws = 8, io_ws = 8;
  const int id = ex_create(path.c_str(), EX_CLOBBER | EX_ALL_INT64_API, &comp_ws, &io_ws);
  if (id < 0) throw fail("ex_create failed");
  struct Closer {
    int id;
    ~Closer() { ex_close(id); }
  } closer{id};
  auto ok = [&](int rc, const char* what) {
    if (rc < 0) throw fail(what);
  };
  ex_set_max_name_length(id, kNameLen);
  char title[MAX_LINE_LENGTH + 1];
  std::snprintf(title, sizeof title, "fragfind export: t = %.9g s (cycle %lld)", snap.time, snap.cycle);
  ok(ex_put_init(id, title, dim, static_cast<int64_t>(nn), static_cast<int64_t>(ne),
                 static_cast<int64_t>(used.size()), 0, 0),
     "ex_put_init");

  // The run record: one QA record, and information lines of at most 80 characters.
  {
    std::time_t now = std::time(nullptr);
    char date[16], hms[16];
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    std::strftime(hms, sizeof hms, "%H:%M:%S", std::gmtime(&now));
    std::string q[4] = {rec.program, frag::buildinfo::version(), date, hms};
    for (auto& s : q) s.resize(std::min<std::size_t>(s.size(), MAX_STR_LENGTH));
    char* qa[1][4];
    for (int i = 0; i < 4; ++i) qa[0][i] = q[i].data();
    ok(ex_put_qa(id, 1, qa), "ex_put_qa");
    std::vector<std::string> lines;
    auto add = [&](const std::string& s) {
      for (std::size_t i = 0; i < s.size() || i == 0; i += MAX_LINE_LENGTH) lines.push_back(s.substr(i, MAX_LINE_LENGTH));
    };
    add("program: " + rec.program + " " + frag::buildinfo::version() + " (git " + frag::buildinfo::git_hash() + ", " + frag::buildinfo::compiler() + ")");
    add(std::string("date: ") + date + "T" + hms + "Z");
    add("command_line: " + rec.command_line);
    for (const auto& [k, v] : rec.options) add("option " + k + " = " + v);
    for (const auto& in : rec.inputs) add("input: " + in.path + " sha256 " + in.sha256 + " schema " + in.schema);
    std::vector<char*> ptr;
    for (auto& l : lines) ptr.push_back(l.data());
    ok(ex_put_info(id, static_cast<int>(ptr.size()), ptr.data()), "ex_put_info");
  }

  // Coordinates (initial), id maps (global ids + 1: Exodus ids are positive).
  {
    std::vector<double> c[3];
    for (int d = 0; d < 3; ++d) c[d].resize(nn);
    for (std::size_t n = 0; n < nn; ++n)
      for (int d = 0; d < 3; ++d) c[d][n] = x0[3 * n + d];
    ok(ex_put_coord(id, c[0].data(), c[1].data(), dim == 3 ? c[2].data() : nullptr), "ex_put_coord");
    char xn[] = "X", yn[] = "Y", zn[] = "Z";
    char* cn[3] = {xn, yn, zn};
    ok(ex_put_coord_names(id, cn), "ex_put_coord_names");
    std::vector<int64_t> nmap(nn), emap;
    for (std::size_t n = 0; n < nn; ++n) nmap[n] = node_id[n] + 1;
    for (auto p : used)
      for (auto e : blocks[p]) emap.push_back(mesh.elem_id[e] + 1);
    ok(ex_put_id_map(id, EX_NODE_MAP, nmap.data()), "ex_put_id_map (nodes)");
    ok(ex_put_id_map(id, EX_ELEM_MAP, emap.data()), "ex_put_id_map (elements)");
  }

  // Blocks: connectivity (1-based), names, the DEBRIS property.
  const char* type = mesh.type == ElementType::hex8 ? "HEX8" : "QUAD4";
  for (auto p : used) {
    const auto bid = static_cast<ex_entity_id>(p + 1);
    ok(ex_put_block(id, EX_ELEM_BLOCK, bid, type, static_cast<int64_t>(blocks[p].size()), npe, 0, 0, 0), "ex_put_block");
    std::vector<int64_t> c;
    c.reserve(blocks[p].size() * static_cast<std::size_t>(npe));
    for (auto e : blocks[p])
      for (int k = 0; k < npe; ++k) c.push_back(conn[e * static_cast<std::size_t>(npe) + k] + 1);
    ok(ex_put_conn(id, EX_ELEM_BLOCK, bid, c.data(), nullptr, nullptr), "ex_put_conn");
    ok(ex_put_name(id, EX_ELEM_BLOCK, bid, mesh.parts[p].name.c_str()), "ex_put_name");
  }
  {
    char pn[] = "DEBRIS";
    char* pnames[1] = {pn};
    ok(ex_put_prop_names(id, EX_ELEM_BLOCK, 1, pnames), "ex_put_prop_names");
    for (auto p : used)
      ok(ex_put_prop(id, EX_ELEM_BLOCK, static_cast<ex_entity_id>(p + 1), "DEBRIS", mesh.parts[p].debris ? 1 : 0),
         "ex_put_prop");
  }

  // Variables: nodal displacements and velocities; element mass, status, the snapshot's fields.
  std::vector<std::string> nvar_names;
  const char* axes = "XYZ";
  for (int d = 0; d < dim; ++d) nvar_names.push_back(std::string("DISP") + axes[d]);
  for (int d = 0; d < dim; ++d) nvar_names.push_back(std::string("VEL") + axes[d]);
  std::vector<std::string> evar_names{"MASS", "STATUS"};
  std::vector<std::vector<double>> evals;  // per variable, mesh order
  evals.push_back(mesh.mass);
  evals.emplace_back(snap.status.begin(), snap.status.end());
  for (const auto& f : kElemVars) {
    const auto& v = snap.*(f.member);
    if (v.size() != ne) continue;
    evar_names.push_back(f.name);
    evals.push_back(v);
  }
  if (snap.criterion.size() == ne) {
    evar_names.push_back("CRITERION");
    evals.emplace_back(snap.criterion.begin(), snap.criterion.end());
  }
  if (snap.density.size() != ne) {  // DENSITY = mass over the current volume
    std::vector<double> rho(ne);
    for (std::size_t e = 0; e < ne; ++e) {
      double xyz[24];
      for (int k = 0; k < npe; ++k)
        for (int d = 0; d < 3; ++d) xyz[3 * k + d] = snap.x[3 * static_cast<std::size_t>(conn[e * npe + k]) + d];
      rho[e] = mesh.mass[e] / element_volume(mesh.type, mesh.domain, xyz);
    }
    evar_names.push_back("DENSITY");
    evals.push_back(std::move(rho));
  }
  auto put_names = [&](ex_entity_type t, std::vector<std::string>& names, const char* what) {
    std::vector<char*> ptr;
    for (auto& n : names) ptr.push_back(n.data());
    ok(ex_put_variable_param(id, t, static_cast<int>(names.size())), what);
    ok(ex_put_variable_names(id, t, static_cast<int>(names.size()), ptr.data()), what);
  };
  put_names(EX_NODAL, nvar_names, "nodal variable names");
  put_names(EX_ELEM_BLOCK, evar_names, "element variable names");
  std::vector<int> truth(used.size() * evar_names.size(), 1);
  ok(ex_put_truth_table(id, EX_ELEM_BLOCK, static_cast<int>(used.size()), static_cast<int>(evar_names.size()),
                        truth.data()),
     "ex_put_truth_table");
  ok(ex_put_time(id, 1, &snap.time), "ex_put_time");
  std::vector<double> buf(nn);
  for (int d = 0; d < dim; ++d) {
    for (std::size_t n = 0; n < nn; ++n) buf[n] = snap.x[3 * n + d] - x0[3 * n + d];
    ok(ex_put_nodal_var(id, 1, d + 1, static_cast<int64_t>(nn), buf.data()), "DISP");
    for (std::size_t n = 0; n < nn; ++n) buf[n] = snap.v[3 * n + d];
    ok(ex_put_nodal_var(id, 1, dim + d + 1, static_cast<int64_t>(nn), buf.data()), "VEL");
  }
  for (std::size_t v = 0; v < evals.size(); ++v)
    for (auto p : used) {
      std::vector<double> b;
      b.reserve(blocks[p].size());
      for (auto e : blocks[p]) b.push_back(evals[v][e]);
      ok(ex_put_var(id, 1, EX_ELEM_BLOCK, static_cast<int>(v) + 1, static_cast<ex_entity_id>(p + 1),
                    static_cast<int64_t>(b.size()), b.data()),
         evar_names[v].c_str());
    }
}

}  // namespace frag::fragfind
