// Reading fragments.h5 / debris.h5 into populations (see inputs.h).
#include "stats/inputs.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cstdio>
#include <cmath>
#include <limits>
#include <map>

#include "frag/debris_file.h"
#include "frag/error.h"
#include "frag/fragments_file.h"
#include "frag/h5.h"
#include "frag/record.h"

namespace frag::stats {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void set_velocity(Population& p, const std::vector<double>& v) { p.velocity = v; }

std::vector<PlaneInfo> plane_info(const std::vector<SymmetryPlane>& planes) {
  std::vector<PlaneInfo> out;
  for (const auto& p : planes) out.push_back({p.name, {p.normal[0], p.normal[1], p.normal[2]}});
  return out;
}

// Element mass estimate: median particle mass, else median mass per element of the fragments.
void estimate_element_mass(RunPieces& r, const std::vector<double>& particle_mass, const std::vector<double>& frag_mass,
                           const std::vector<std::int64_t>& frag_elements) {
  if (!particle_mass.empty()) {
    r.element_mass = median(particle_mass);
    r.element_mass_source = "median mass of the " + std::to_string(particle_mass.size()) + " particles";
    return;
  }
  std::vector<double> per;
  for (std::size_t i = 0; i < frag_mass.size() && i < frag_elements.size(); ++i)
    if (frag_elements[i] > 0) per.push_back(frag_mass[i] / frag_elements[i]);
  r.element_mass = median(per);
  r.element_mass_source = per.empty() ? "unknown (no particles, no fragments)"
                                      : "median mass per element of the " + std::to_string(per.size()) + " fragments";
}

RunPieces from_fragments(const std::string& path, const Scene& scene, bool full) {
  RunPieces r;
  r.path = path;
  r.schema = fragments_schema;
  const auto f = h5::File::open_read(path);
  const FragmentSet s = read_fragments(f);
  r.time = s.time;
  const MirrorGeometry g = full ? mirror_geometry(plane_info(s.symmetry_planes), scene, path) : MirrorGeometry{};
  r.fragments = mirror_to_full(s.fragments.mass, full ? std::span<const std::uint32_t>(s.fragments.symmetry_planes)
                                                      : std::span<const std::uint32_t>(), g, &r.mirror);
  set_velocity(r.fragments, s.fragments.velocity);
  r.fragment_planes = s.fragments.symmetry_planes;
  r.fragment_presented_area = s.fragments.presented_area;
  r.particles = replicate_to_full(s.particles.mass, g);
  set_velocity(r.particles, s.particles.v);
  r.initial_mass = s.initial_debris_mass * g.copies();
  r.lumped_mass = s.lumped.mass * g.copies();
  r.lump_limit = s.lumped.mass_limit;
  estimate_element_mass(r, s.particles.mass, s.fragments.mass, s.fragments.n_elements);
  return r;
}

RunPieces from_debris(const std::string& path, const Scene& scene, bool full, const std::string& made_from) {
  RunPieces r;
  r.path = path;
  r.schema = debris_schema;
  r.has_subgrid = true;
  const DebrisFile d = read_debris(path);
  const MirrorGeometry g = full ? mirror_geometry(plane_info(d.symmetry_planes), scene, path) : MirrorGeometry{};
  const Debris& D = d.debris;
  // Split the rows by kind; children are put back together per source particle
  // (mass conserved exactly by subgrid; velocity from the summed momentum).
  std::vector<double> fm, fv, pm, pv, cm, cv;
  std::vector<std::uint32_t> fplanes;
  std::map<std::int64_t, std::array<double, 4>> parent;  // source -> mass, momentum
  for (std::size_t i = 0; i < D.size(); ++i) {
    const double* v = &D.velocity[3 * i];
    switch (static_cast<PieceKind>(D.kind[i])) {
      case PieceKind::fragment:
        fm.push_back(D.mass[i]);
        fv.insert(fv.end(), v, v + 3);
        fplanes.push_back(D.symmetry_planes[i]);
        break;
      case PieceKind::particle:
        pm.push_back(D.mass[i]);
        pv.insert(pv.end(), v, v + 3);
        break;
      case PieceKind::child: {
        cm.push_back(D.mass[i]);
        cv.insert(cv.end(), v, v + 3);
        auto& a = parent[D.source[i]];
        a[0] += D.mass[i];
        for (int c = 0; c < 3; ++c) a[c + 1] += D.mass[i] * v[c];
        break;
      }
      default:
        throw input_error("file '" + path + "', dataset '/debris/kind' row " + std::to_string(i) + ": kind " +
                          std::to_string(D.kind[i]) + " is not 0 (fragment), 1 (particle) or 2 (child)");
    }
  }
  std::vector<double> whole_m = pm, whole_v = pv;
  for (const auto& [src, a] : parent) {
    whole_m.push_back(a[0]);
    for (int c = 0; c < 3; ++c) whole_v.push_back(a[0] > 0 ? a[c + 1] / a[0] : 0.0);
  }
  r.fragments = mirror_to_full(fm, full ? std::span<const std::uint32_t>(fplanes) : std::span<const std::uint32_t>(), g,
                               &r.mirror);
  set_velocity(r.fragments, fv);
  r.fragment_planes = fplanes;
  r.fragment_presented_area.assign(fm.size(), std::numeric_limits<double>::quiet_NaN());
  r.particles = replicate_to_full(whole_m, g);
  set_velocity(r.particles, whole_v);
  r.subgrid = r.fragments;
  Population rest = replicate_to_full(pm, g);
  set_velocity(rest, pv);
  r.subgrid.append(rest);
  Population ch = replicate_to_full(cm, g);
  set_velocity(ch, cv);
  r.subgrid.append(ch);
  r.lumped_mass = d.lumped.mass * g.copies();
  r.lump_limit = d.lumped.mass_limit;
  {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "sub-grid with K_f = %.4g MPa m^1/2 (an assumption: the paper gives none), Grady alpha %.4g, "
                  "children's exponent %.4g (%s)",
                  d.parameters.fracture_toughness / 1e6, d.parameters.grady_alpha, d.fit.alpha,
                  d.fit.exponent_source.c_str());
    r.subgrid_note = buf;
  }
  // The initial mass, when subgrid copies it from the fragments file (root attribute).
  const auto f = h5::File::open_read(path);
  if (f.has_attr("initial_debris_mass")) {
    r.initial_mass = f.attr_double("initial_debris_mass") * g.copies();
  } else if (!made_from.empty()) {
    r.initial_mass = read_fragments(h5::File::open_read(made_from)).initial_debris_mass * g.copies();
  }
  std::vector<std::int64_t> none;
  estimate_element_mass(r, whole_m, {}, none);
  return r;
}

}  // namespace

MirrorGeometry mirror_geometry(const std::vector<PlaneInfo>& planes, const Scene& scene, const std::string& file) {
  MirrorGeometry g;
  const MeshDomain dom = scene.domain();
  if (dom == MeshDomain::sector3d) g.k = sectors_in_cylinder(scene.sector_angle());
  for (std::size_t i = 0; i < planes.size() && i < 32; ++i) {
    const double* n = planes[i].normal;
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(len > 0)) throw input_error("file '" + file + "', symmetry plane '" + planes[i].name + "': zero normal");
    const double nz = std::abs(n[2]) / len;
    if (nz < 1e-6) {
      if (dom != MeshDomain::sector3d)
        throw input_error("file '" + file + "', symmetry plane '" + planes[i].name +
                          "' contains the axis, but the scene's domain is not a 3D sector");
      g.sector_planes |= 1u << i;
    } else if (nz > 1 - 1e-6) {
      g.axial_planes |= 1u << i;
    } else {
      throw input_error("file '" + file + "', symmetry plane '" + planes[i].name +
                        "': expected a plane through the axis or normal to it");
    }
  }
  if (std::popcount(g.sector_planes) > 2)
    throw input_error("file '" + file + "': more than two symmetry planes through the axis");
  return g;
}

std::vector<RunInput> distinct_runs(const std::vector<std::string>& inputs, std::vector<std::string>* notes) {
  // SHA-256 of the fragments files among the inputs
  std::map<std::string, std::string> frag_sha;  // path -> digest
  std::vector<std::string> schema(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const auto f = h5::File::open_read(inputs[i]);
    schema[i] = f.has_attr("schema") ? f.attr_string("schema") : "";
    if (schema[i] == fragments_schema) frag_sha[inputs[i]] = sha256_file(inputs[i]);
  }
  std::map<std::string, std::string> covered;    // fragments path -> (a) debris path made from it
  std::map<std::string, std::string> made_from;  // debris path -> the fragments path it was made from
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    if (schema[i] != debris_schema) continue;
    const auto f = h5::File::open_read(inputs[i]);
    if (!f.has("provenance/inputs")) continue;
    const auto g = f.open_group("provenance/inputs");
    for (const auto& c : g.children()) {
      const auto in = g.open_group(c);
      if (!in.has_attr("sha256")) continue;
      const std::string sha = in.attr_string("sha256");
      for (const auto& [path, d] : frag_sha)
        if (d == sha) {
          covered.emplace(path, inputs[i]);
          made_from[inputs[i]] = path;
        }
    }
  }
  std::vector<RunInput> out;
  for (const auto& in : inputs) {
    const auto it = covered.find(in);
    if (it == covered.end()) {
      const auto m = made_from.find(in);
      out.push_back(RunInput{in, m == made_from.end() ? "" : m->second});
    } else if (notes) {
      notes->push_back("'" + in + "' is the fragments file '" + it->second +
                       "' was made from: counted once, through the debris file");
    }
  }
  return out;
}

RunPieces load_run(const std::string& path, const Scene& scene, bool full_cylinder, const std::string& made_from) {
  std::string schema;
  {
    const auto f = h5::File::open_read(path);
    if (!f.has_attr("schema"))
      throw input_error("file '" + path + "': no 'schema' attribute; expected a fragments.h5 (" +
                        std::string(fragments_schema) + ") or debris.h5 (" + debris_schema + ")");
    schema = f.attr_string("schema");
  }
  RunPieces r;
  if (schema == fragments_schema)
    r = from_fragments(path, scene, full_cylinder);
  else if (schema == debris_schema)
    r = from_debris(path, scene, full_cylinder, made_from);
  else
    throw input_error("file '" + path + "': schema '" + schema + "'; expected " + fragments_schema + " or " +
                      debris_schema);
  if (scene.domain() == MeshDomain::plane_strain)
    r.domain_note = "plane strain: masses are per metre of length, not a cylinder's fragments";
  else if (scene.domain() == MeshDomain::axisymmetric)
    r.domain_note = "axisymmetric: every piece is a ring about the axis";
  return r;
}

}  // namespace frag::stats
