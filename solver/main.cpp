// solver: explicit Lagrangian dynamics of a mesh from the mesher.
//
//   solver mesh.h5 -o run.h5 [--scene scene.toml] [--restart] [--threads N] [--quiet] [--force]
//   mpirun -np N solver mesh.h5 -o run.h5 ...   (built with FRAG_MPI: a distributed run, one
//                                                METIS part per rank; solver/README.md)
//
// Reads the mesh (schema frag.mesh) and the scene's [solver] section (the
// scene embedded in mesh.h5's provenance unless --scene is given), runs to
// the scene's end time and writes run.h5 (schema frag.run, docs/formats.md)
// with an XDMF time series beside it. Exit codes: frag/error.h.
#include <cmath>
#include <cstdio>

#include "frag/cli.h"
#include "frag/error.h"
#include "frag/h5.h"
#include "frag/mesh.h"
#include "frag/progress.h"
#include "frag/record.h"
#include "frag/scene.h"
#include "frag/units.h"
#include "solver/driver.h"
#if FRAG_MPI
#include "solver/mpi_domain.h"
#endif

namespace {
// The mesh and the scene the solver runs it with must agree: every material of the
// mesh is in the scene's library, and each element's mass is the scene's density of
// its material times its volume (a scene with another density than the mesher's would
// otherwise fail later as a numerical failure).
void check_mesh_against_scene(const frag::Mesh& mesh, const frag::Scene& scene, const std::string& input) {
  const std::string W = "mesh '" + input + "'";
  std::vector<double> rho(mesh.materials.size(), 0.0);
  for (std::size_t k = 0; k < mesh.materials.size(); ++k) {
    const std::string& name = mesh.materials[k];
    if (!scene.materials().has(name))
      throw frag::input_error(W + ", '/materials': material '" + name + "' is not in the materials of scene '" +
                              scene.source() + "'");
    rho[k] = scene.materials().get(name).density;
  }
  for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
    const auto k = mesh.material[e];
    if (k < 0 || static_cast<std::size_t>(k) >= rho.size())
      throw frag::input_error(W + ", '/elements/material': row " + std::to_string(e) + " is " + std::to_string(k) +
                              ", expected 0.." + std::to_string(static_cast<long long>(rho.size()) - 1));
    const double want = rho[static_cast<std::size_t>(k)] * mesh.volume[e];
    if (!(std::fabs(mesh.mass[e] - want) <= 1e-6 * std::fabs(want))) {
      char buf[512];
      std::snprintf(buf, sizeof buf,
                    ", '/elements/mass': row %zu is %.9g kg, but scene '%s' gives material '%s' the density %.9g "
                    "kg/m^3, i.e. %.9g kg for its volume %.9g m^3: the mesh was made with another density "
                    "(mesh again with this scene, or run with the mesh's own scene)",
                    e, mesh.mass[e], scene.source().c_str(), mesh.materials[static_cast<std::size_t>(k)].c_str(),
                    rho[static_cast<std::size_t>(k)], want, mesh.volume[e]);
      throw frag::input_error(W + buf);
    }
  }
}
}  // namespace

int main(int argc, char** argv) {
#if FRAG_MPI
  // Started by mpirun: a distributed run (MPI initialised); else nothing changes.
  frag::solver::mpi::Session mpi(argc, argv);
#endif
  const int code = frag::run_tool("solver", [&]() {
#if FRAG_MPI
   try {
#endif
    // 1. Options.
    CLI::App app{"solver: explicit Lagrangian dynamics (3D hexahedra, 2D axisymmetric or plane-strain "
                 "quadrilaterals; Johnson-Cook, Mie-Gruneisen, JWL programmed burn, SPH particles)"};
    std::string input;
    frag::CommonOptions common;
    bool restart = false;
    app.add_option("mesh", input, "input mesh (mesh.h5, from the mesher)")->required();
    frag::add_common_options(app, common);
    app.add_flag("--restart", restart,
                 "resume from the last checkpoint in OUTPUT.work/ (same result as a run never stopped)");
    std::string stop_at;
    app.add_option("--stop-at", stop_at,
                   "stop at the first cycle ending at or after this simulated time (e.g. \"120 us\"), with a "
                   "checkpoint there and the work folder kept, for --restart later (a run split into jobs; the "
                   "result is that of a run never stopped)");
    frag::parse_command_line(app, argc, argv);
    frag::RunRecord rec = frag::RunRecord::start("solver", argc, argv);
    frag::apply_common_options(common, rec);
#if FRAG_MPI
    if (mpi.active()) {
      if (mpi.rank() != 0) frag::set_quiet(true);  // rank 0 speaks for the run
      rec.add_option("mpi_ranks", std::to_string(mpi.size()));
    }
#endif

    // 2. Inputs: the mesh and the scene.
    auto f = frag::h5::File::open_read(input);
    f.check_schema("frag.mesh", 1);
    frag::Mesh mesh = frag::read_mesh(f);
    f = {};
    const frag::Scene scene = frag::scene_for_stage(common.scene, input);
    check_mesh_against_scene(mesh, scene, input);
    rec.scene_text = scene.text();
    rec.scene_source = scene.source();
    rec.add_input(input);
    rec.add_option("restart", restart ? "true" : "false");
    for (const auto& [k, v] : scene.section("solver").resolved()) rec.add_option(k, v);
    frag::info("solver: " + std::to_string(mesh.num_elements()) + " elements, " + std::to_string(mesh.num_nodes()) +
               " nodes; scene " + scene.source() + "\n" + rec.options_text());

    // 3. Compute and write.
    frag::solver::RunOptions ro;
    ro.input = input;
    ro.output = common.output;
    ro.force = common.force;
    ro.restart = restart;
    ro.quiet = common.quiet;
    if (!stop_at.empty()) {
      ro.stop_after = frag::units::parse_quantity(stop_at, frag::units::Dim::time, "--stop-at");
      if (!(ro.stop_after >= 0)) throw frag::input_error("--stop-at: '" + stop_at + "' is not a time >= 0");
      ro.checkpoint_at_stop = true;
      rec.add_option("stop_at", stop_at);
    }
#if FRAG_MPI
    if (mpi.active()) ro.distribute = frag::solver::mpi::make_domain;
#endif
    const auto s = [&] {
      try {
        return frag::solver::run(std::move(mesh), scene, rec, ro);  // the solver takes the mesh over
      } catch (const frag::Error& e) {
        // The initial-mesh checks of the solver name the element; say which file it is in.
        const std::string m = e.what();
        if (e.code() == frag::ExitCode::bad_input && m.rfind("solver: ", 0) == 0)
          throw frag::input_error("mesh '" + input + "': " + m.substr(8));
        throw;
      }
    }();

    // 4. Summary.
#if FRAG_MPI
    if (mpi.rank() != 0) return 0;
#endif
    if (s.stopped) {
      std::printf("solver: stopped at t = %.6g us (--stop-at), cycle %lld, with a checkpoint in %s.work/: run the "
                  "same command with --restart (and without --stop-at, or a later one) to go on\n",
                  s.time * 1e6, s.cycles, common.output.c_str());
      return 0;
    }
    std::printf(
        "solver: %lld cycles to t = %.6g us, %zu snapshots, energy error %.3e, %.1f s wall (%.3f s in the cycles, "
        "%.3g ms per cycle) -> %s\n",
        s.cycles, s.time * 1e6, s.snapshots, s.energy_error, s.wall_seconds, s.cycle_seconds,
        s.cycles_timed > 0 ? 1e3 * s.cycle_seconds / static_cast<double>(s.cycles_timed) : 0.0, common.output.c_str());
    return 0;
#if FRAG_MPI
   } catch (...) {
      mpi.pause_before_error();  // another rank than 0: rank 0 reports an error all ranks met, and ends them
      throw;
   }
#endif
  });
#if FRAG_MPI
  return mpi.finish(code);
#else
  return code;
#endif
}
