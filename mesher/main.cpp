// mesher SCENE.toml -o mesh.h5: builds the mesh of a scene with gmsh.
#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "frag/cli.h"
#include "frag/error.h"
#include "frag/mesh.h"
#include "frag/output.h"
#include "frag/progress.h"
#include "frag/record.h"
#include "frag/scene.h"
#include "mesher/mesher.h"

int main(int argc, char** argv) {
  return frag::run_tool("mesher", [&] {
    // 1. Options.
    CLI::App app{"mesher: builds the mesh of a scene (structured hexahedra, or quadrilaterals for 2D domains)"};
    frag::CommonOptions common;
    std::string scene_path;
    double size = 0, max_memory = 0;
    long long wall_elements = 0;
    bool scene_doc = false;
    app.add_option("scene", scene_path, "scene file (TOML)");
    frag::add_common_options(app, common, /*output_required=*/false, /*with_scene=*/false);
    auto* o_size = frag::add_key_option(app, "--size", size, "mesh", "size", "element size in m (overrides [mesh] size)");
    auto* o_wall = frag::add_key_option(app, "--wall-elements", wall_elements, "mesh", "wall_elements",
                                        "elements through each hollow part (overrides [mesh] wall_elements)");
    auto* o_mem = frag::add_key_option(app, "--max-memory", max_memory, "mesh", "max_memory",
                                       "memory limit in bytes, or e.g. \"8 GB\" (overrides [mesh] max_memory)");
    app.add_flag("--scene-doc", scene_doc, "print the scene format reference (docs/scene.md) and exit");
    frag::parse_command_line(app, argc, argv);
    if (scene_doc) {
      std::cout << frag::scene_doc();
      return 0;
    }
    if (scene_path.empty()) throw frag::usage_error("no scene file given");
    if (common.output.empty()) throw frag::usage_error("no output given (-o mesh.h5)");
    auto rec = frag::RunRecord::start("mesher", argc, argv);
    frag::apply_common_options(common, rec);

    // 2. Inputs.
    frag::Scene scene = frag::Scene::load(scene_path);
    frag::AtomicOutput out(common.output, common.force, {scene_path});
    const std::string xdmf = frag::side_file_path(common.output, "", ".xdmf");
    frag::check_side_file(xdmf, common.output, common.force, {scene_path});
    frag::mesher::Options opt = frag::mesher::options_from_scene(scene);
    if (*o_size) opt.size = opt.axial_size = size;
    if (*o_wall) opt.wall_elements = static_cast<int>(wall_elements);  // within the declared range
    if (*o_mem) opt.max_memory = max_memory;
    rec.scene_text = scene.text();
    rec.scene_source = scene_path;
    rec.add_input(scene_path);
    rec.add_option("size", opt.size);
    rec.add_option("axial_size", opt.axial_size);
    rec.add_option("wall_elements", opt.wall_elements);
    rec.add_option("core_ratio", opt.core_ratio);
    rec.add_option("max_memory", opt.max_memory);
    frag::info(rec.options_text());

    // 3. Mesh.
    auto t0 = std::chrono::steady_clock::now();
    frag::mesher::Plan plan;
    frag::Mesh mesh = frag::mesher::build_mesh(scene, opt, &plan);
    double t_mesh = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    // 4. Write.
    {
      auto f = frag::h5::File::create(out.temp_path());
      f.set_schema("frag.mesh", 1);
      frag::write_mesh(f, mesh);
      rec.write(f);
      f.close();  // checked: a write that failed in the flush is an output error
    }
    std::string name = std::filesystem::path(common.output).filename().string();
    frag::XdmfGrid g;
    g.name = "mesh";
    g.geometry_path = "/nodes/position";
    g.topology_path = "/elements/connectivity";
    g.num_nodes = mesh.num_nodes();
    g.num_elements = mesh.num_elements();
    g.type = mesh.type;
    g.fields = {{"part", "/elements/part", false, 1, "Int", 4},
                {"material", "/elements/material", false, 1, "Int", 4},
                {"volume", "/elements/volume", false, 1, "Float", 8},
                {"min_scaled_jacobian", "/elements/quality/min_scaled_jacobian", false, 1, "Float", 8},
                {"aspect_ratio", "/elements/quality/aspect_ratio", false, 1, "Float", 8}};
    // The XDMF written before either is renamed: a failed write leaves neither.
    frag::AtomicOutput side(xdmf, common.force, {scene_path}, frag::AtomicOutput::Lock::no);
    frag::write_file(side.temp_path(), frag::xdmf_text(name, {g}), xdmf);
    out.commit();
    side.commit();

    // 5. Summary.
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double msj = 1, ar = 1;
    for (std::size_t e = 0; e < mesh.num_elements(); ++e) {
      msj = std::min(msj, mesh.min_scaled_jacobian[e]);
      ar = std::max(ar, mesh.aspect_ratio[e]);
    }
    std::cout << "mesh " << common.output << ": " << mesh.num_elements() << " " << frag::to_string(mesh.type)
              << " elements, " << mesh.num_nodes() << " nodes, " << plan.elements_around << " around, "
              << mesh.parts.size() << " parts\n";
    for (std::size_t p = 0; p < mesh.parts.size(); ++p) {
      double v = 0, mass = 0;
      std::size_t n = 0;
      for (std::size_t e = 0; e < mesh.num_elements(); ++e)
        if (mesh.part[e] == static_cast<int>(p)) {
          v += mesh.volume[e];
          mass += mesh.mass[e];
          ++n;
        }
      std::cout << "  part " << mesh.parts[p].name << " (" << mesh.parts[p].material << "): " << n
                << " elements, volume " << v << " m^3, mass " << mass << " kg\n";
    }
    std::cout << "  min scaled Jacobian " << msj << ", max aspect ratio " << ar << "\n"
              << "  meshing " << t_mesh << " s, peak memory " << ru.ru_maxrss / 1024.0 << " MB (estimate "
              << plan.memory_estimate / 1e6 << " MB)\n";
    return 0;
  });
}
