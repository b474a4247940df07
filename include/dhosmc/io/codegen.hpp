// `dhosmc codegen`: a design turned into one C99 .c/.h pair (<math.h> only) with K, P and the
// window baked in, and a test-vector header of the paper's closed loop (Section 6) computed by
// the library. The interface of the generated files is fixed; see the header comment they carry.
#pragma once

#include <limits>
#include <string>

#include "dhosmc/design/design.hpp"

namespace dhosmc {

struct CodegenOptions {
  std::string controller;            ///< "delayed-hosmc" or "hosmc"
  std::string scalar;                ///< "float" or "double"
  std::string name = "dhosmc_ctrl";  ///< prefix of every identifier and of the file names
  double chi = 0, eta = 0;           ///< delayed HOSMC only (have_chi, have_eta)
  bool have_chi = false, have_eta = false;
  double step = 0;  ///< the sampling step h
  double psi_min = 0;
  bool have_psi_min = false;
  double u_max = std::numeric_limits<double>::infinity();             ///< inf: no saturation
  double v_min = 0, v_max = std::numeric_limits<double>::infinity();  ///< hosmc only
  bool have_v_min = false, have_v_max = false;
  bool semi_implicit = false;
  /// "explicit" or "semi-implicit" (the same as semi_implicit); "consistent" is refused
  /// (kConsistentRefusal); "": semi_implicit decides.
  std::string discretization;
  std::string on_nonfinite = "hold";     ///< "hold" or "zero"
  long long vectors = 2000;              ///< samples of the test vectors
  std::string design_source = "design";  ///< names the design in messages and in the files
};

/// The largest window (η/h + 1 samples) and the most test-vector samples codegen writes.
inline constexpr int kCodegenMaxWindow = 1000000;
inline constexpr long long kCodegenMaxVectors = 1000000;
/// Why codegen (and the fixed core, the C API) has no `discretization = "consistent"`
/// (docs/embedded.md): its measured cost on a controller board.
inline constexpr const char* kConsistentRefusal =
    "its implicit solve needs double (residual <= 1e-10) and 9 evaluations of the norm's "
    "quadratic form a sample (42 at worst) on the paper's loop, where a Cortex-M4F's double step "
    "already takes 25,800 instructions against the 1,500 of a float step; use semi-implicit "
    "(the same feedback at the measured V)";

struct GeneratedController {
  std::string header, source, vectors;  ///< NAME.h, NAME.c, NAME_vectors.h
};

/// The three files' text. Every parameter is checked by the fixed core's own rules
/// (norm_setup and the parameter rules of kernel.h, ilf_params_init) on the values converted to
/// the scalar; throws InputError naming the option (or the design) otherwise.
GeneratedController generate_controller(const Design& design, const CodegenOptions& options);

/// generate_controller, then NAME.h, NAME.c and NAME_vectors.h written into `out_dir` together
/// (built aside, moved into place only when all three are complete; nothing written on an error).
void write_generated_controller(const Design& design, const CodegenOptions& options,
                                const std::string& out_dir);

/// kernel.h's text as compiled into the program, split before its function section
/// ("#ifndef DHOSMC_KERNEL_TYPES_ONLY" / "---- functions ----"): types + functions == kernel.h.
struct KernelText {
  std::string types, functions;
};
KernelText kernel_text();

}  // namespace dhosmc
