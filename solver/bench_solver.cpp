// bench_solver: nanoseconds per element-cycle of the solver's cycle, on 1 and
// 2 threads, and peak memory per element.
//
// Mesh: the Test 2 mesh is not available yet (the mesher is being written), so
// a structured box stands in: an iron slab (Johnson-Cook strength, Mie-
// Gruneisen) on a Composition B layer (JWL, programmed burn) lit on its axis.
// Cycles are timed after the detonation has swept the charge and the iron
// yields (the state is advanced first, then timed in rounds).
//
//   bench_solver [cells_x=48] [cells_z=48] [cycles per round=20]
//   bench_solver mesh.h5 [advance to, us = 15] [cycles per round=10]
//   bench_solver --models a_mesh.h5 b_mesh.h5 ... [--window us = 5]
// The second form runs a mesher mesh (e.g. Test 2's) with the scene embedded
// in it, advanced first to the given time. The third (issue #8) runs each
// mesh to its scene's end time on one thread and prints its element-cycles,
// wall time and the answer it gives: the mean radial velocity of its first
// probe ring over the last `window` (e.g. the axisymmetric Test 5 against its
// 45 degree sector, tests/solver/data/test5_axi_sector_scene.toml).
#include <omp.h>

#include "frag/cli.h"
#include "frag/error.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "frag/materials.h"
#include "frag/mesh.h"
#include "frag/h5.h"
#include "frag/scene.h"
#include "solver/driver.h"
#include "solver/simulation.h"

using namespace frag::solver;

namespace {

// CPU time of the process [s] (both threads summed on two).
double cpu_now() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

long peak_rss_kb() {
  std::ifstream f("/proc/self/status");
  std::string k;
  long v = 0;
  while (f >> k) {
    if (k == "VmHWM:") {
      f >> v;
      return v;
    }
  }
  return 0;
}

frag::Mesh box(int n, int nz, double h, double charge_height) {
  frag::Mesh m;
  auto nid = [&](int i, int j, int k) { return (static_cast<long long>(k) * (n + 1) + j) * (n + 1) + i; };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        m.x.insert(m.x.end(), {i * h, j * h, k * h});
        m.node_id.push_back(nid(i, j, k));
      }
  const auto& lib = frag::MaterialLibrary::builtin();
  const double rho[2] = {lib.get("armco_iron").density, lib.get("composition_b").density};
  long long e = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i, ++e) {
        m.conn.insert(m.conn.end(), {nid(i, j, k), nid(i + 1, j, k), nid(i + 1, j + 1, k), nid(i, j + 1, k),
                                     nid(i, j, k + 1), nid(i + 1, j, k + 1), nid(i + 1, j + 1, k + 1),
                                     nid(i, j + 1, k + 1)});
        m.elem_id.push_back(e);
        const int mat = (k + 0.5) * h < charge_height ? 1 : 0;
        m.material.push_back(mat);
        m.part.push_back(mat);
        m.volume.push_back(h * h * h);
        m.mass.push_back(rho[mat] * h * h * h);
      }
  m.materials = {"armco_iron", "composition_b"};
  m.parts.resize(2);
  m.parts[0].name = "plate";
  m.parts[1].name = "charge";
  return m;
}

// Times `cycles` cycles in 5 rounds on 1 and on 2 threads and prints the figures.
void time_rounds(Simulation& sim, int cycles) {
  const std::size_t ne = sim.elements().size();
  std::vector<double> cpu1, one, two;
  auto round = [&](int threads) {
    omp_set_num_threads(threads);
    const double t0 = omp_get_wtime(), c0 = cpu_now();
    for (int c = 0; c < cycles; ++c) sim.step(1.0);
    const double k = 1e9 / (static_cast<double>(cycles) * ne);
    if (threads == 1) cpu1.push_back((cpu_now() - c0) * k);
    return (omp_get_wtime() - t0) * k;
  };
  round(1);
  for (int r = 0; r < 5; ++r) one.push_back(round(1));
  for (int r = 0; r < 5; ++r) two.push_back(round(2));
  std::sort(one.begin(), one.end());
  std::sort(two.begin(), two.end());
  std::sort(cpu1.begin(), cpu1.end());
  std::printf("1 thread : median %.0f ns, best %.0f ns per element-cycle wall (CPU time: median %.0f, best %.0f)\n",
              one[2], one[0], cpu1[2], cpu1[0]);
  std::printf("2 threads: median %.0f ns, best %.0f ns per element-cycle wall; speed-up best %.2f, median %.2f\n",
              two[2], two[0], one[0] / two[0], one[2] / two[2]);
}

int bench_mesh_file(const std::string& path, double t_advance, int cycles) {
  const long rss0 = peak_rss_kb();
  auto f = frag::h5::File::open_read(path);
  f.check_schema("frag.mesh", 1);
  frag::Mesh mesh = frag::read_mesh(f);
  f = {};
  const frag::Scene scene = frag::scene_for_stage("", path);
  const long rss_mesh = peak_rss_kb();
  const std::size_t ne = mesh.num_elements(), nn = mesh.num_nodes();
  SolverSetup setup = setup_from_scene(scene, mesh);
  Simulation sim(std::move(mesh), std::move(setup));  // as the solver program does: the mesh is taken over
  const long rss_sim = peak_rss_kb();
  const double w0 = omp_get_wtime();
  sim.run_to(t_advance);
  double maxeps = 0, maxburn = 0;
  for (double e : sim.state().hist.eps_p) maxeps = std::max(maxeps, e);
  for (double b : sim.state().hist.burn_fraction) maxburn = std::max(maxburn, b);
  std::printf("bench_solver: %s, %zu elements, %zu nodes; advanced to %.2f us in %lld cycles (%.1f s wall), "
              "max eps_p %.3f, energy error %.2e\n",
              path.c_str(), ne, nn, sim.time() * 1e6, sim.cycle(), omp_get_wtime() - w0, maxeps,
              sim.energy().error);
  sim.reset_phase_times();
  time_rounds(sim, cycles);
  // Each phase's share of the cycle over all timed rounds (1 and 2 threads).
  const PhaseTimes& p = sim.phase_times();
  const double T = p.total() > 0 ? 100.0 / p.total() : 0.0;
  std::printf("phases (%% of the cycle, all rounds): forces %.1f, assemble %.1f, nodes %.1f, kinematics %.1f, "
              "materials %.1f, particles and contact %.1f, conversion %.1f, cracks (cohesive, closing, insertion) "
              "%.1f, dt %.1f, energy %.1f\n",
              p.forces * T, p.assemble * T, p.nodes * T, p.kinematics * T, p.materials * T, p.particles * T,
              p.conversion * T, p.cracks * T, p.dt * T, p.energy * T);
  if (sim.crack().on)
    std::printf("faces mode: %zu faces broken, %zu nodes added (%zu nodes now)\n", sim.crack().faces_broken,
                sim.crack().nodes_added, sim.nodes().size());
  std::printf("peak memory: %.0f bytes per element for the solver's state (%.0f with the mesh read and taken over: "
              "the process's peak per element; peak RSS %ld kB; at the end: %.0f bytes per element)\n",
              1024.0 * (rss_sim - rss_mesh) / ne, 1024.0 * (rss_sim - rss0) / ne, peak_rss_kb(),
              1024.0 * peak_rss_kb() / ne);
  return 0;
}

// Runs a mesher mesh to its scene's end time on one thread: element-cycles,
// wall time and the terminal velocity of its first probe ring.
int bench_models(const std::vector<std::string>& paths, double window) {
  omp_set_num_threads(1);
  double first_cost = 0;
  for (const auto& path : paths) {
    auto f = frag::h5::File::open_read(path);
    f.check_schema("frag.mesh", 1);
    const frag::Mesh mesh = frag::read_mesh(f);
    f = {};
    const frag::Scene scene = frag::scene_for_stage("", path);
    const double end = scene.section("solver").number("end_time");
    Simulation sim(mesh, setup_from_scene(scene, mesh));
    History hist(probe_rings(mesh));
    const double w0 = omp_get_wtime();
    double element_cycles = 0;
    while (sim.time() < end) {
      sim.step(end);
      hist.record(sim);
      element_cycles += static_cast<double>(sim.elements().size() - sim.conversions());  // one particle per conversion
    }
    const double wall = omp_get_wtime() - w0;
    const auto cols = hist.columns();
    const std::vector<double>& t = cols[0].values;
    double v = 0, n = 0;
    std::string probe = "(no probe)";
    for (const auto& c : cols)
      if (c.name.size() > 9 && c.name.ends_with("_velocity")) {
        probe = c.name;
        for (std::size_t i = 0; i < t.size(); ++i)
          if (t[i] >= t.back() - window) v += c.values[i], n += 1;
        break;
      }
    if (first_cost == 0) first_cost = element_cycles;
    std::printf("bench_solver models: %s (%s, %zu elements): %lld cycles, %.4g element-cycles (%.3g x the first), "
                "%.2f s wall on 1 thread (%.0f ns per element-cycle); %s over the last %.1f us %.1f m/s, energy "
                "error %.2e\n",
                path.c_str(), frag::to_string(mesh.domain), mesh.num_elements(), sim.cycle(), element_cycles,
                element_cycles / first_cost, wall, 1e9 * wall / element_cycles, probe.c_str(), window * 1e6,
                n > 0 ? v / n : 0.0, sim.energy().error);
  }
  return 0;
}

}  // namespace

namespace {
int bench_box(int n, int nz, int cycles, bool one_thread);
}

int main(int argc, char** argv) {
  return frag::run_tool("bench_solver", [&] {
    CLI::App app{"bench_solver: nanoseconds per element-cycle of the solver's cycle on 1 and 2 threads, and peak "
                 "memory per element (a benchmark: it prints its figures, asserts nothing).\n"
                 "  bench_solver [CELLS_X=48] [CELLS_Z=48] [CYCLES=20]     a box, iron on Composition B\n"
                 "    (--one-thread: the box's 1-thread rounds only, as scripts/bench_vs_lulesh runs it)\n"
                 "  bench_solver MESH.h5 [ADVANCE_US=15] [CYCLES=10]       a mesher mesh with its scene\n"
                 "  bench_solver --models A.h5 B.h5 ... [--window US=5]     each mesh to its scene's end time"};
    std::vector<std::string> args, models;
    double window_us = 5;
    bool one_thread = false;
    app.add_option("args", args, "CELLS_X CELLS_Z CYCLES, or MESH.h5 ADVANCE_US CYCLES")->expected(0, 3);
    app.add_option("--models", models, "meshes run to their scene's end time on one thread (issue #8)");
    app.add_option("--window", window_us, "us; averaging window of the probe velocity for --models")
        ->check(CLI::PositiveNumber);
    app.add_flag("--one-thread", one_thread, "box: time the 1-thread rounds only (no 2-thread rounds)");
    frag::parse_command_line(app, argc, argv);
    if (!models.empty()) return bench_models(models, window_us * 1e-6);
    auto number = [&](std::size_t i, double dflt, const char* what) { return frag::positional_number(args, i, dflt, what); };
    if (!args.empty() && args[0].size() > 3 && args[0].ends_with(".h5"))
      return bench_mesh_file(args[0], number(1, 15, "ADVANCE_US") * 1e-6, static_cast<int>(number(2, 10, "CYCLES")));
    return bench_box(static_cast<int>(number(0, 48, "CELLS_X")), static_cast<int>(number(1, 48, "CELLS_Z")),
                     static_cast<int>(number(2, 20, "CYCLES")), one_thread);
  });
}

namespace {
// The box's state mix at the start of the timed rounds: the shares of the
// iron that yields in the last step (eps_p_rate > 0), of the charge that is
// fully burnt (F = 1), and of the elements that have failed (D >= 1) or been
// converted.
void print_state_mix(const Simulation& sim) {
  const auto& el = sim.elements();
  const auto& h = sim.state().hist;
  double metal = 0, yielding = 0, yielded = 0, charge = 0, burnt = 0, failed = 0;
  for (std::size_t e = 0; e < el.size(); ++e) {
    if (el.material[e] == 0) {
      metal += 1;
      yielding += h.eps_p_rate[e] > 0 ? 1 : 0;
      yielded += h.eps_p[e] > 0 ? 1 : 0;
    } else {
      charge += 1;
      burnt += h.burn_fraction[e] >= 1.0 ? 1 : 0;
    }
    failed += (el.status[e] != 0 || h.damage[e] >= 1.0) ? 1 : 0;
  }
  std::printf("state mix: iron %.0f%% of the elements, %.1f%% of it yielding (%.1f%% has yielded, eps_p > 0); "
              "Composition B %.0f%%, %.1f%% of it burnt (F = 1); failed or converted %.1f%% (damage is off in the "
              "box)\n",
              100 * metal / el.size(), 100 * yielding / std::max(metal, 1.0), 100 * yielded / std::max(metal, 1.0),
              100 * charge / el.size(),
              100 * burnt / std::max(charge, 1.0), 100 * failed / el.size());
}

int bench_box(int n, int nz, int cycles, bool one_thread) {
  const double h = 1e-3;
  const long rss0 = peak_rss_kb();
  frag::Mesh mesh = box(n, nz, h, 0.4 * nz * h);
  Params prm;
  prm.initiation_point = {0.5 * n * h, 0.5 * n * h, 0.0};
  SolverSetup su;
  su.params = prm;
  for (const auto& name : mesh.materials)
    su.models.push_back(make_material_model(frag::MaterialLibrary::builtin().get(name), prm));
  // Symmetry planes on the four sides and a rigid wall under the charge (a
  // tamped slab): the free edges of a box tangle where the products turn round
  // them or stream into vacuum, which the element-to-particle conversion of
  // the fracture issue is there to handle.
  for (int side = 0; side < 5; ++side) {
    BoundaryCondition b;
    const int axis = side / 2;  // side 4: the bottom face z = 0
    const double val = side % 2 == 0 ? 0.0 : n * h;
    b.name = "side" + std::to_string(side);
    b.normal = {0, 0, 0};
    b.normal[axis] = side % 2 == 0 ? -1.0 : 1.0;
    for (std::size_t i = 0; i < mesh.num_nodes(); ++i)
      if (std::abs(mesh.x[3 * i + axis] - val) < 1e-9) b.nodes.push_back(static_cast<std::int32_t>(i));
    su.boundaries.push_back(b);
  }
  const std::size_t ne = mesh.num_elements();
  const long rss_mesh = peak_rss_kb();
  Simulation sim(mesh, su);
  mesh = frag::Mesh{};  // the solver keeps its own copy of what it needs
  const long rss_sim = peak_rss_kb();

  // Advance until the charge has burnt and the plate yields.
  const double t_swept = 0.4 * nz * h / 7980.0 * 1.3;
  sim.run_to(t_swept);
  double maxeps = 0;
  for (double e : sim.state().hist.eps_p) maxeps = std::max(maxeps, e);
  std::printf("bench_solver: box %d x %d x %d = %zu elements (%.0f%% Composition B), advanced to %.2f us "
              "(%lld cycles), max eps_p %.3f\n",
              n, n, nz, ne, 40.0, sim.time() * 1e6, sim.cycle(), maxeps);

  // Wall time per element-cycle; and the process CPU time, which time slicing
  // by other processes on a shared machine does not inflate (on one thread it
  // is the cost of the cycle; on two, the sum over both threads).
  std::vector<double> cpu1, cpu2;
  auto round = [&](int threads) {
    omp_set_num_threads(threads);
    sim.reset_phase_times();
    const double t0 = omp_get_wtime(), c0 = cpu_now();
    for (int c = 0; c < cycles; ++c) sim.step(1.0);
    const double k = 1e9 / (static_cast<double>(cycles) * ne);
    (threads == 1 ? cpu1 : cpu2).push_back((cpu_now() - c0) * k);
    return (omp_get_wtime() - t0) * k;
  };
  print_state_mix(sim);
  round(1);  // warm-up
  std::vector<double> one, two;
  // Each phase's median over the rounds.
  std::vector<PhaseTimes> ph1, ph2;
  for (int r = 0; r < 5; ++r) {
    one.push_back(round(1));
    ph1.push_back(sim.phase_times());
  }
  for (int r = 0; r < (one_thread ? 0 : 5); ++r) {
    two.push_back(round(2));
    ph2.push_back(sim.phase_times());
  }
  auto median_phases = [](std::vector<PhaseTimes> v) {
    PhaseTimes m{};
    if (v.empty()) return m;
    for (double PhaseTimes::*f : {&PhaseTimes::forces, &PhaseTimes::assemble, &PhaseTimes::nodes,
                                  &PhaseTimes::kinematics, &PhaseTimes::materials, &PhaseTimes::dt,
                                  &PhaseTimes::energy}) {
      std::vector<double> x;
      for (const auto& p : v) x.push_back(p.*f);
      std::sort(x.begin(), x.end());
      m.*f = x[x.size() / 2];
    }
    return m;
  };
  const PhaseTimes p1 = median_phases(ph1), p2 = median_phases(ph2);
  std::sort(cpu1.begin(), cpu1.end());
  std::sort(cpu2.begin(), cpu2.end());
  std::sort(one.begin(), one.end());
  std::sort(two.begin(), two.end());
  std::printf("1 thread : median %.0f ns, best %.0f ns per element-cycle (5 rounds of %d cycles)\n", one[2], one[0],
              cycles);
  if (one_thread) {
    std::printf("CPU time  : 1 thread median %.0f, best %.0f ns per element-cycle\n", cpu1[cpu1.size() / 2], cpu1[0]);
  } else {
    std::printf("2 threads: median %.0f ns, best %.0f ns per element-cycle; speed-up best %.2f, median %.2f\n",
                two[2], two[0], one[0] / two[0], one[2] / two[2]);
    std::printf("CPU time  : 1 thread median %.0f, best %.0f ns; 2 threads (both summed) median %.0f, best %.0f ns "
                "per element-cycle\n",
                cpu1[cpu1.size() / 2], cpu1[0], cpu2[cpu2.size() / 2], cpu2[0]);
  }
  auto phases = [&](const char* label, const PhaseTimes& p) {
    const double k = 1e9 / (static_cast<double>(cycles) * ne);
    std::printf("  phases %s (ns/element-cycle, medians over the rounds): forces %.0f, assemble %.0f, nodes %.0f, kinematics %.0f, "
                "materials %.0f, dt %.0f, energy %.0f\n",
                label, p.forces * k, p.assemble * k, p.nodes * k, p.kinematics * k, p.materials * k, p.dt * k,
                p.energy * k);
  };
  phases("1 thread ", p1);
  if (!one_thread) phases("2 threads", p2);
  // A hash of the state after the timed rounds (positions, velocities, stress,
  // pressure, energy; FNV-1a over the bits): equal between two builds that
  // compute the same results bit for bit, with --one-thread (the 2-thread
  // rounds are deterministic too, but start from another cycle count).
  std::uint64_t hash = 1469598103934665603ull;
  auto mix = [&](const std::vector<double>& v) {
    for (double x : v) {
      std::uint64_t b;
      std::memcpy(&b, &x, sizeof b);
      hash = (hash ^ b) * 1099511628211ull;
    }
  };
  mix(sim.nodes().x);
  mix(sim.nodes().v);
  mix(sim.state().s);
  mix(sim.state().p);
  mix(sim.state().e);
  std::printf("state hash after %lld cycles: %016llx\n", sim.cycle(), static_cast<unsigned long long>(hash));
  std::printf("peak memory: %.0f bytes per element for the solver's state (%.0f with the input mesh; peak RSS %ld kB)\n",
              1024.0 * (rss_sim - rss_mesh) / ne, 1024.0 * (rss_sim - rss0) / ne, peak_rss_kb());
  std::printf("timings on a shared machine are noisy: compare medians, and rerun on an idle machine\n");
  return 0;
}
}  // namespace
