// The run file (schema frag.run): writer and reader. See frag/run_file.h and
// docs/formats.md ("Run").
#include "frag/run_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "frag/error.h"
#include "frag/record.h"

namespace frag {
namespace {

std::string snapshot_name(std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu", k);
  return buf;
}

// One per-element optional field of a snapshot: name, units, components, member.
struct ElemField {
  const char* name;
  const char* units;
  std::size_t cols;
  std::vector<double> Snapshot::*member;
};
const ElemField kElemDoubleFields[] = {
    {"damage", "1", 1, &Snapshot::damage},
    {"fracture_factor", "1", 1, &Snapshot::fracture_factor},
    {"density", "kg/m^3", 1, &Snapshot::density},
    {"pressure", "Pa", 1, &Snapshot::pressure},
    {"von_mises", "Pa", 1, &Snapshot::von_mises},
    {"eps_p", "1", 1, &Snapshot::eps_p},
    {"eps_p_rate", "1/s", 1, &Snapshot::eps_p_rate},
    {"temperature", "K", 1, &Snapshot::temperature},
    {"burn_fraction", "1", 1, &Snapshot::burn_fraction},
    {"internal_energy", "J/kg", 1, &Snapshot::internal_energy},
    {"strain_rate", "1/s", 6, &Snapshot::strain_rate},
    {"mass", "kg", 1, &Snapshot::mass},
};

struct PartDoubleField {
  const char* name;
  const char* units;
  std::size_t cols;
  std::vector<double> Particles::*member;
  Range range = Range::any();  // checked on read
};
const PartDoubleField kPartDoubleFields[] = {
    {"position", "m", 3, &Particles::x, Range::finite()},
    {"velocity", "m/s", 3, &Particles::v, Range::finite()},
    {"mass", "kg", 1, &Particles::mass, Range::positive()},
    {"volume", "m^3", 1, &Particles::volume, Range::non_negative()},
    {"internal_energy", "J", 1, &Particles::internal_energy},
    {"stress", "Pa", 6, &Particles::stress},
    {"damage", "1", 1, &Particles::damage},
    {"conversion_time", "s", 1, &Particles::conversion_time},
    {"conversion_strain_rate", "1/s", 6, &Particles::conversion_strain_rate},
    {"relative_kinetic_energy", "J", 1, &Particles::relative_kinetic_energy},
};

[[noreturn]] void internal(const std::string& m) { throw Error(ExitCode::internal, m); }

template <class T>
void check_len(const std::vector<T>& v, std::size_t n, const std::string& what) {
  if (v.size() != n)
    internal("run file writer: " + what + " has " + std::to_string(v.size()) + " entries, expected " +
             std::to_string(n));
}

std::vector<long long> expect_dims(std::size_t cols) {
  if (cols == 1) return {-1};
  return {-1, static_cast<long long>(cols)};
}

template <class T>
void write_cols(const h5::Group& g, const std::string& name, const std::vector<T>& v, std::size_t cols,
                const std::string& units) {
  if (cols == 1)
    g.write<T>(name, std::span<const T>(v), {v.size()}, units);
  else
    g.write<T>(name, std::span<const T>(v), {v.size() / cols, cols}, units);
}

// Reads a dataset of `rows` x `cols`, checking shape and units.
template <class T>
std::vector<T> read_rows(const h5::Group& g, const std::string& name, std::size_t rows, std::size_t cols,
                         const std::string& units, const Range& range = Range::any()) {
  std::vector<std::size_t> dims;
  auto v = g.read<T>(name, h5::Expect{expect_dims(cols), units, range}, &dims);
  if (dims.empty() || dims[0] != rows)
    throw input_error(g.where(name) + ": has " + (dims.empty() ? std::string("no") : std::to_string(dims[0])) +
                      " rows, expected " + std::to_string(rows));
  return v;
}

}  // namespace

// ---- Particles --------------------------------------------------------------
void Particles::resize(std::size_t n) {
  x.resize(3 * n);
  v.resize(3 * n);
  mass.resize(n);
  volume.resize(n);
  material.resize(n);
  internal_energy.resize(n);
  stress.resize(6 * n);
  damage.resize(n);
  conversion_time.resize(n);
  conversion_strain_rate.resize(6 * n);
  source_element.resize(n);
  relative_kinetic_energy.resize(n);
  criterion.resize(n);
}

void Particles::push_back_from(const Particles& o, std::size_t i) {
  for (const auto& f : kPartDoubleFields) {
    const auto& src = o.*(f.member);
    auto& dst = this->*(f.member);
    dst.insert(dst.end(), src.begin() + static_cast<std::ptrdiff_t>(f.cols * i),
               src.begin() + static_cast<std::ptrdiff_t>(f.cols * (i + 1)));
  }
  material.push_back(o.material[i]);
  source_element.push_back(o.source_element[i]);
  criterion.push_back(o.criterion[i]);
}

void write_particles(const h5::Group& g, const Particles& p) {
  const std::size_t n = p.size();
  for (const auto& f : kPartDoubleFields) {
    check_len(p.*(f.member), f.cols * n, std::string("particles/") + f.name);
    write_cols(g, f.name, p.*(f.member), f.cols, f.units);
  }
  check_len(p.material, n, "particles/material");
  check_len(p.source_element, n, "particles/source_element");
  check_len(p.criterion, n, "particles/criterion");
  g.write<std::int32_t>("material", p.material, "index");
  g.write<std::int64_t>("source_element", p.source_element, "index");
  g.write<std::uint8_t>("criterion", p.criterion, "flag");
  g.set_attr("count", static_cast<long long>(n));
}

Particles read_particles(const h5::Group& g, long long num_materials, long long num_elements) {
  Particles p;
  const char* probe = "mass";
  if (!g.has(probe)) throw input_error(g.where(probe) + ": missing (particle dataset)");
  const std::size_t n = g.dims(probe).empty() ? 0 : g.dims(probe)[0];
  for (const auto& f : kPartDoubleFields) {
    if (!g.has(f.name)) throw input_error(g.where(f.name) + ": missing (particle dataset)");
    p.*(f.member) = read_rows<double>(g, f.name, n, f.cols, f.units, f.range);
  }
  for (const char* name : {"material", "source_element", "criterion"})
    if (!g.has(name)) throw input_error(g.where(name) + ": missing (particle dataset)");
  p.material = read_rows<std::int32_t>(g, "material", n, 1, "index");
  p.source_element = read_rows<std::int64_t>(g, "source_element", n, 1, "index");
  p.criterion = read_rows<std::uint8_t>(g, "criterion", n, 1, "flag");
  for (std::size_t i = 0; i < n; ++i) {
    if (num_materials >= 0 && (p.material[i] < 0 || p.material[i] >= num_materials))
      throw input_error(g.where("material") + ": row " + std::to_string(i) + " is " +
                        std::to_string(p.material[i]) + ", expected 0.." + std::to_string(num_materials - 1));
    if (num_elements >= 0 && (p.source_element[i] < -1 || p.source_element[i] >= num_elements))
      throw input_error(g.where("source_element") + ": row " + std::to_string(i) + " is " +
                        std::to_string(p.source_element[i]) + ", expected -1.." +
                        std::to_string(num_elements - 1));
  }
  return p;
}

// ---- field names --------------------------------------------------------------
const std::vector<std::string>& snapshot_field_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v{"nodes/position", "nodes/velocity", "elements/status", "elements/criterion"};
    for (const auto& f : kElemDoubleFields) v.push_back(std::string("elements/") + f.name);
    v.push_back("particles");
    return v;
  }();
  return names;
}

// ---- writing --------------------------------------------------------------
namespace {
// Schema, the record and an empty /snapshots, around a /mesh that `mesh` writes.
template <class WriteMesh>
void write_header(const h5::File& f, const RunRecord* rec, WriteMesh mesh) {
  f.set_schema(run_schema, run_schema_version);
  mesh();
  if (rec) rec->write(f);
  auto s = f.create_group("snapshots");
  s.set_attr("count", 0LL);
}
}  // namespace

void write_run_header(const h5::File& f, const Mesh& mesh, const RunRecord* rec) {
  write_header(f, rec, [&] { write_mesh(f.create_group("mesh"), mesh); });
}

void write_run_header(const h5::File& f, const h5::File& source, const RunRecord* rec) {
  write_header(f, rec, [&] {
    if (H5Ocopy(source.id(), "/mesh", f.id(), "mesh", H5P_DEFAULT, H5P_DEFAULT) < 0)
      throw output_error("cannot copy /mesh from '" + source.file_name() + "' into '" + f.file_name() + "'");
  });
}

std::size_t append_snapshot(const h5::File& f, const Snapshot& s) {
  auto snaps = f.open_group("snapshots");
  const auto k = static_cast<std::size_t>(snaps.attr_int("count"));
  const auto nn = f.dims("mesh/nodes/position").at(0);
  const auto ne = f.dims("mesh/elements/id").at(0);

  auto g = snaps.create_group(snapshot_name(k));
  g.set_attr("time", s.time);
  g.set_attr("cycle", s.cycle);

  auto gn = g.create_group("nodes");
  const bool split = !s.conn.empty();
  const std::size_t nns = split ? s.node_id.size() : static_cast<std::size_t>(nn);
  check_len(s.x, 3 * nns, "nodes/position");
  check_len(s.v, 3 * nns, "nodes/velocity");
  gn.write_rows<double>("position", s.x, 3, "m");
  gn.write_rows<double>("velocity", s.v, 3, "m/s");

  auto ge = g.create_group("elements");
  if (split) {  // the mesh has split along crack faces: this snapshot's own nodes and connectivity
    if (ne == 0 || s.conn.size() % static_cast<std::size_t>(ne) != 0)
      internal("run file writer: elements/connectivity has " + std::to_string(s.conn.size()) + " entries for " +
               std::to_string(ne) + " elements");
    gn.write<std::int64_t>("id", s.node_id, "index");
    ge.write_rows<std::int64_t>("connectivity", s.conn, s.conn.size() / static_cast<std::size_t>(ne), "index");
  }
  if (!s.crack_face.empty()) {
    check_len(s.crack_opening, s.crack_face.size(), "cracks/opening");
    auto gc = g.create_group("cracks");
    gc.write<std::int64_t>("face", s.crack_face, "index");
    gc.write<double>("opening", s.crack_opening, "1");
  }
  check_len(s.status, ne, "elements/status");
  ge.write<std::uint8_t>("status", s.status, "flag");
  if (!s.criterion.empty()) {
    check_len(s.criterion, ne, "elements/criterion");
    ge.write<std::uint8_t>("criterion", s.criterion, "flag");
  }
  for (const auto& fd : kElemDoubleFields) {
    const auto& v = s.*(fd.member);
    if (v.empty()) continue;
    check_len(v, fd.cols * ne, std::string("elements/") + fd.name);
    write_cols(ge, fd.name, v, fd.cols, fd.units);
  }
  if (s.has_particles) write_particles(g.create_group("particles"), s.particles);

  snaps.set_attr("count", static_cast<long long>(k + 1));
  return k;
}

void write_run_history(const h5::File& f, const std::vector<HistoryColumn>& columns) {
  auto g = f.require_group("history");
  std::size_t rows = columns.empty() ? 0 : columns.front().values.size();
  for (const auto& c : columns) {
    check_len(c.values, rows, "history/" + c.name);
    g.write<double>(c.name, c.values, c.units);
  }
  g.set_attr("count", static_cast<long long>(rows));
}

// ---- reading --------------------------------------------------------------
void check_run_schema(const h5::File& f) { f.check_schema(run_schema, run_schema_version); }

std::vector<SnapshotInfo> list_snapshots(const h5::Group& root) {
  if (!root.has("snapshots")) throw input_error(root.where("snapshots") + ": missing (group of output times)");
  auto snaps = root.open_group("snapshots");
  if (!snaps.has_attr("count"))
    throw input_error(root.where("snapshots") + ": attribute 'count' missing");
  const long long count = snaps.attr_int("count");
  std::vector<SnapshotInfo> out;
  for (long long k = 0; k < count; ++k) {
    const auto name = snapshot_name(static_cast<std::size_t>(k));
    if (!snaps.has(name))
      throw input_error(snaps.where(name) + ": missing (count says " + std::to_string(count) + " snapshots)");
    auto g = snaps.open_group(name);
    for (const char* a : {"time", "cycle"})
      if (!g.has_attr(a)) throw input_error(snaps.where(name) + ": attribute '" + a + "' missing");
    const double t = g.attr_double("time");
    Range::non_negative().check(t, snaps.where(name) + ", attribute 'time' (s)");
    out.push_back({static_cast<std::size_t>(k), t, g.attr_int("cycle")});
  }
  return out;
}

std::size_t find_snapshot(const std::vector<SnapshotInfo>& list, double time, const std::string& file) {
  auto list_times = [&] {
    std::ostringstream os;
    os.precision(9);
    for (std::size_t i = 0; i < list.size(); ++i) os << (i ? ", " : "") << list[i].time;
    return os.str();
  };
  if (list.empty()) throw input_error("file '" + file + "': no snapshots, so no output time " + std::to_string(time));
  double gap = std::numeric_limits<double>::infinity();
  std::vector<double> t;
  for (const auto& s : list) t.push_back(s.time);
  std::sort(t.begin(), t.end());
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] > t[i - 1]) gap = std::min(gap, t[i] - t[i - 1]);
  std::size_t best = 0;
  for (std::size_t i = 1; i < list.size(); ++i)
    if (std::abs(list[i].time - time) < std::abs(list[best].time - time)) best = i;
  const double tol = std::isfinite(gap) ? 1e-2 * gap : 1e-6 * std::max(std::abs(list[best].time), 1e-300);
  if (!(std::abs(list[best].time - time) <= tol)) {
    std::ostringstream os;
    os.precision(9);
    os << "file '" << file << "': no snapshot at time " << time << " s; the times there are " << list_times()
       << " s";
    throw input_error(os.str());
  }
  return best;
}

Snapshot read_snapshot(const h5::Group& root, std::size_t k, const Mesh& mesh, const SnapshotRequest& req) {
  for (const auto* list : {&req.required, &req.optional})
    for (const auto& r : *list)
      if (std::find(snapshot_field_names().begin(), snapshot_field_names().end(), r) == snapshot_field_names().end())
        internal("read_snapshot: unknown field '" + r + "'");
  auto wanted = [&](const std::string& name) {
    return std::find(req.required.begin(), req.required.end(), name) != req.required.end();
  };
  auto optional = [&](const std::string& name) {
    return std::find(req.optional.begin(), req.optional.end(), name) != req.optional.end();
  };
  const auto snaps = root.open_group("snapshots");
  const auto name = snapshot_name(k);
  if (!snaps.has(name)) throw input_error(snaps.where(name) + ": missing (no snapshot " + std::to_string(k) + ")");
  const auto g = snaps.open_group(name);
  const std::size_t nn = mesh.num_nodes(), ne = mesh.num_elements();

  // Reads `field` (a path below g) when requested or (read_all_present and present).
  auto take = [&](const std::string& field) {
    const bool present = g.has(field);
    if (wanted(field) && !present) throw input_error(g.where(field) + ": missing (needed here)");
    return present && (wanted(field) || optional(field) || req.read_all_present);
  };

  Snapshot s;
  s.time = g.attr_double("time");
  Range::non_negative().check(s.time, g.where("") + " attribute 'time' (s)");
  s.cycle = g.attr_int("cycle");
  std::size_t nns = nn;
  if (g.has("elements/connectivity")) {  // faces mode, split mesh: the snapshot's own nodes
    std::vector<std::size_t> dims;
    s.node_id = g.read<std::int64_t>("nodes/id", h5::Expect{{-1}, "index"}, &dims);
    nns = s.node_id.size();
    s.conn = read_rows<std::int64_t>(g, "elements/connectivity", ne, static_cast<std::size_t>(mesh.npe()), "index");
    for (auto c : s.conn)
      if (c < 0 || static_cast<std::size_t>(c) >= nns)
        throw input_error(g.where("elements/connectivity") + ": node index " + std::to_string(c) + " outside 0.." +
                          std::to_string(nns - 1));
  }
  if (take("nodes/position")) s.x = read_rows<double>(g, "nodes/position", nns, 3, "m", Range::finite());
  if (take("nodes/velocity")) s.v = read_rows<double>(g, "nodes/velocity", nns, 3, "m/s", Range::finite());
  if (g.has("cracks/face")) {
    s.crack_face = g.read<std::int64_t>("cracks/face", h5::Expect{{-1}, "index"});
    s.crack_opening = read_rows<double>(g, "cracks/opening", s.crack_face.size(), 1, "1", Range::non_negative().or_inf());
  }
  if (take("elements/status")) {
    s.status = read_rows<std::uint8_t>(g, "elements/status", ne, 1, "flag");
    for (std::size_t e = 0; e < ne; ++e)
      if (s.status[e] > 2)
        throw input_error(g.where("elements/status") + ": row " + std::to_string(e) + " is " +
                          std::to_string(s.status[e]) + ", expected 0 (active), 1 (converted) or 2 (eroded)");
  }
  if (take("elements/criterion")) s.criterion = read_rows<std::uint8_t>(g, "elements/criterion", ne, 1, "flag");
  for (const auto& f : kElemDoubleFields) {
    const std::string path = std::string("elements/") + f.name;
    if (take(path)) s.*(f.member) = read_rows<double>(g, path, ne, f.cols, f.units);
  }
  s.has_particles = false;
  if (take("particles")) {
    s.particles = read_particles(g.open_group("particles"), static_cast<long long>(mesh.materials.size()),
                                 static_cast<long long>(ne));
    s.has_particles = true;
  }
  return s;
}

std::vector<HistoryColumn> read_run_history(const h5::Group& root) {
  std::vector<HistoryColumn> out;
  if (!root.has("history")) return out;
  auto g = root.open_group("history");
  for (const auto& name : g.children()) {
    HistoryColumn c;
    c.name = name;
    c.units = g.units(name);
    c.values = g.read<double>(name, h5::Expect{{-1}, ""});
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace frag
