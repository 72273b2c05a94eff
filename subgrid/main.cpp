// subgrid: splits each SPH particle of a fragments file into sub-grid debris
// with Grady's size (7) and a power law fitted to the fragments (paper
// section 2.3; docs/physics.md, "subgrid").
//
//   subgrid fragments.h5 -o debris.h5 [--fracture-toughness "80 MPa m^1/2"] ...
//
// Exit codes: docs (frag/error.h): 0 ok, 2 usage, 3 bad input (including too
// few fragments to fit when a particle needs splitting), 5 output.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "frag/cli.h"
#include "frag/debris_file.h"
#include "frag/error.h"
#include "frag/fragments_file.h"
#include "frag/mesh.h"
#include "frag/output.h"
#include "frag/progress.h"
#include "frag/record.h"
#include "frag/scene.h"
#include "subgrid/params.h"
#include "subgrid/subgrid.h"

namespace {

void print_summary(const frag::DebrisFile& d, const std::string& out_path) {
  using frag::ParticleStatus;
  const auto& N = d.counts;
  const auto& F = d.fit;
  const auto& C = d.conservation;
  const auto& P = d.parameters;
  std::printf("subgrid: wrote %s\n", out_path.c_str());
  std::printf("  K_f = %.4g MPa m^1/2 (an assumption: the paper gives none), alpha(7) = %.6g, k = %.4g, rate = %s, "
              "velocity = %s, seed = %lld (%s)\n",
              P.fracture_toughness / 1e6, P.grady_alpha, P.shape_factor, P.rate_measure.c_str(), P.velocity.c_str(),
              P.seed, P.rng.c_str());
  if (F.exponent_source == "fitted")
    std::printf("  power law: alpha = %.4f +/- %.4f (b = %.4f), fitted to %lld of %lld fragments (>= %lld elements) "
                "above m_lo = %.4g kg, KS distance %.4f\n",
                F.alpha, F.alpha_se, F.b, F.n_used, F.n_eligible, F.min_elements, F.m_lo, F.ks_distance);
  else if (F.exponent_source == "given")
    std::printf("  power law: alpha = %.4f (b = %.4f), given\n", F.alpha, F.b);
  else
    std::printf("  power law: not fitted (too few fragments; no particle needed splitting)\n");
  if (F.aspect_n > 0)
    std::printf("  aspect ratio = exp(%.4f %+.4f ln(m / 1 kg)), from %lld fragments\n", F.aspect_c0, F.aspect_c1, F.aspect_n);
  else
    std::printf("  aspect ratio: no fragments to fit (NaN for particles and children)\n");
  std::printf("  fragments %lld, particles %lld -> children %lld\n", N.fragments, N.particles, N.children);
  for (int s = 0; s < frag::particle_status_count; ++s)
    std::printf("    %-16s %lld\n", frag::particle_status_name(static_cast<ParticleStatus>(s)), N.by_status[s]);
  if (N.draw_limit) std::printf("    (draw limit reached for %lld particles; rest coarsened)\n", N.draw_limit);
  const auto& q = d.rate_distribution.quantiles;
  std::printf("  stretching rate [1/s]: min %.3g, 5%% %.3g, median %.3g, 95%% %.3g, max %.3g (%lld not usable)\n", q[0],
              q[1], q[2], q[3], q[4], d.rate_distribution.n_invalid);
  const auto& g = d.grady_mass_distribution.quantiles;
  std::printf("  Grady mass [kg]: min %.3g, 5%% %.3g, median %.3g, 95%% %.3g, max %.3g\n", g[0], g[1], g[2], g[3], g[4]);
  std::printf("  conservation (out vs in): mass %.3e, momentum %.3e (of sum m|v|), K+U %.3e; K - transfer %.3e; "
              "transfer U->K %.6g J\n",
              C.mass_rel_error, C.momentum_rel_error, C.energy_rel_error, C.kinetic_rel_error, C.transferred);
  std::printf("  worst particle: mass %.3e, momentum %.3e, energy %.3e\n", C.max_parent_mass_error,
              C.max_parent_momentum_error, C.max_parent_energy_error);
}

}  // namespace

int main(int argc, char** argv) {
  return frag::run_tool("subgrid", [&]() -> int {
    // 1. Options: the input, the common options, and every [subgrid] key as --<key>.
    CLI::App app{"subgrid: Grady power-law subdivision of SPH particles (fragments.h5 -> debris.h5)"};
    std::string input;
    app.add_option("input", input, "fragments file (frag.fragments)")->required();
    frag::CommonOptions common;
    frag::add_common_options(app, common);
    std::map<std::string, std::string> given;
    const frag::SectionSpec& spec = frag::scene_spec("subgrid");
    std::map<std::string, std::string> texts;
    for (const auto& ks : spec.keys) {
      std::string help = ks.help;
      if (!ks.default_value.empty()) help += " [scene default " + ks.default_value + "]";
      if (ks.dim != frag::units::Dim::none) help += std::string(" (") + frag::units::si_unit(ks.dim) + ", a unit may be written)";
      app.add_option(frag::subgrid::cli_flag(ks.key), texts[ks.key], "overrides [subgrid] " + ks.key + ": " + help);
    }
    frag::parse_command_line(app, argc, argv);
    for (const auto& ks : spec.keys)
      if (app.count(frag::subgrid::cli_flag(ks.key))) given[ks.key] = texts[ks.key];

    auto rec = frag::RunRecord::start("subgrid", argc, argv);
    frag::apply_common_options(common, rec);

    // 2. Scene and parameters (command line over scene over defaults).
    const frag::Scene scene = frag::scene_for_stage(common.scene, input);
    std::vector<std::pair<std::string, std::string>> resolved;
    const frag::subgrid::Params prm =
        frag::subgrid::resolve_params(scene.section("subgrid"), scene.seed(), given, &resolved);
    rec.scene_text = scene.text();
    rec.scene_source = scene.source();
    rec.seed = static_cast<long long>(prm.split.seed);
    rec.add_option("input", input);
    for (const auto& [k, v] : resolved) rec.add_option(k, v);
    frag::info("subgrid: resolved options\n" + rec.options_text());

    // 3. Input.
    frag::AtomicOutput out(common.output, common.force, {input});
    const std::string xdmf = frag::side_file_path(common.output, "", ".xdmf");
    frag::check_side_file(xdmf, common.output, common.force, {input});
    rec.add_input(input);
    const frag::FragmentSet set = frag::read_fragments(frag::h5::File::open_read(input));
    frag::info("subgrid: " + std::to_string(set.fragments.size()) + " fragments, " +
               std::to_string(set.particles.size()) + " particles");

    // 4. Compute.
    const frag::DebrisFile d = frag::subgrid::run_subgrid(set, prm, "file '" + input + "'");

    // 5. Write.
    {
      auto f = frag::h5::File::create(out.temp_path());
      frag::write_debris(f, d);
      rec.write(f);
      f.close();  // checked: a write that failed in the flush is an output error
    }
    out.commit();
    // The XDMF beside it (ParaView): every piece as a point at its centre of mass.
    {
      frag::XdmfGrid g;
      g.name = "debris";
      g.points = true;
      g.geometry_path = "/debris/position";
      g.num_nodes = g.num_elements = d.debris.mass.size();
      g.fields = {{"mass", "/debris/mass", true, 1, "Float", 8},
                  {"velocity", "/debris/velocity", true, 3, "Float", 8},
                  {"kind", "/debris/kind", true, 1, "UChar", 1},
                  {"material", "/debris/material", true, 1, "Int", 4}};
      frag::write_text_atomic(xdmf, frag::xdmf_text(std::filesystem::path(common.output).filename().string(), {g}));
    }

    // 6. Summary.
    print_summary(d, common.output);
    return 0;
  });
}
