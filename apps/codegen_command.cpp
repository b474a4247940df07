// dhosmc codegen DESIGN.json …: the controller as one C99 .c/.h pair with test vectors
// (io/codegen.hpp).
#include <limits>
#include <memory>
#include <string>

#include "commands.hpp"
#include "dhosmc/io/codegen.hpp"
#include "dhosmc/io/design_file.hpp"

namespace dhosmc::cli {

void register_codegen(CLI::App& app, Action& run) {
  struct Args {
    CodegenOptions o;
    std::string design, out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "codegen", "write a design's controller as C99 (NAME.h, NAME.c) with test vectors");
  c->add_option("design", a->design, "design JSON file (dhosmc design …)")->required();
  c->add_option("--controller", a->o.controller, "delayed-hosmc or hosmc")->required();
  c->add_option("--scalar", a->o.scalar, "float or double")->required();
  c->add_option("--step", a->o.step, "sampling step h > 0 (seconds)")->required();
  CLI::Option* chi = c->add_option("--chi", a->o.chi, "chi > 1 (delayed-hosmc)");
  CLI::Option* eta = c->add_option(
      "--eta", a->o.eta, "delay window eta, a positive multiple of --step (delayed-hosmc)");
  CLI::Option* psi = c->add_option("--psi-min", a->o.psi_min, "floor on Psi >= 0 (delayed-hosmc)");
  c->add_option("--u-max", a->o.u_max, "saturation |u| <= u_max > 0 (default: none)");
  CLI::Option* vmin = c->add_option("--v-min", a->o.v_min, "lower clamp of V >= 0 (hosmc)");
  CLI::Option* vmax =
      c->add_option("--v-max", a->o.v_max, "upper clamp of V (hosmc; default: none)");
  c->add_flag("--semi-implicit", a->o.semi_implicit, "the semi-implicit feedback law");
  c->add_option("--discretization", a->o.discretization,
                "explicit (default) or semi-implicit; consistent is refused (docs/embedded.md)");
  c->add_option("--on-nonfinite", a->o.on_nonfinite, "a NaN or inf in y: hold (default) or zero");
  c->add_option("--name", a->o.name, "prefix of the identifiers and files (default dhosmc_ctrl)");
  c->add_option("--vectors", a->o.vectors, "samples of the test vectors (default 2000)");
  c->add_option("--out", a->out, "folder to write NAME.h, NAME.c, NAME_vectors.h into")->required();
  c->callback([a, chi, eta, psi, vmin, vmax, &run] {
    a->o.have_chi = chi->count() > 0;
    a->o.have_eta = eta->count() > 0;
    a->o.have_psi_min = psi->count() > 0;
    a->o.have_v_min = vmin->count() > 0;
    a->o.have_v_max = vmax->count() > 0;
    run = [a] {
      a->o.design_source = a->design;
      const Design d = read_design_file(a->design);
      write_generated_controller(d, a->o, a->out);
      return 0;
    };
  });
}

}  // namespace dhosmc::cli
