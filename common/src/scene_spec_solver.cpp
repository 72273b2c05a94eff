// Keys of the scene's [solver] section (owned by the solver).
#include "scene_spec_detail.h"

namespace frag::detail {
SectionSpec spec_solver() {
  return {"solver", "Explicit Lagrangian dynamics: time span, outputs, numerical parameters.", false,
          {
              {"end_time", KeyKind::number, Dim::time, "\"100 us\"", "time at which the run stops"},
              {"output_times", KeyKind::number_list, Dim::time, "[]", "snapshot times (the end time is always written)"},
              {"output_fields", KeyKind::string_list, Dim::none,
               "[\"density\", \"pressure\", \"von_mises\", \"eps_p\", \"eps_p_rate\", \"temperature\", \"burn_fraction\", \"internal_energy\", \"strain_rate\"]",
               "element fields written in each snapshot"},
              {"dt_factor", KeyKind::number, Dim::none, "0.67", "safety factor on the stable time step"},
              {"hourglass", KeyKind::number, Dim::none, "0.05", "hourglass coefficient"},
              {"q_linear", KeyKind::number, Dim::none, "0.06", "linear artificial viscosity coefficient c_l"},
              {"q_quadratic", KeyKind::number, Dim::none, "1.5", "quadratic artificial viscosity coefficient c_q"},
              {"checkpoint_interval", KeyKind::number, Dim::time, "0", "simulated time between checkpoints (0 = none)"},
              {"history_interval", KeyKind::integer, Dim::none, "1", "cycles between rows of the time histories"},
          }};
}
}  // namespace frag::detail
