// The JSON file format of a controller design (design/design.hpp).
//
// File format (one JSON object; matrices are arrays of rows):
//   "kind"      "homogeneous" | "lmi"                                  (required)
//   "n"         order, 1..kMaxOrder                                     (required)
//   "K"         [n numbers], the gain row: u = K D_r(Ψ⁻¹) y             (required)
//   "P"         [[n numbers] × n], symmetric, the ILF matrix of eq. (Q)   (required)
//   "X", "Y"    X = P⁻¹ (n×n) and Y = K X (n numbers)                     (optional)
//   "T"         [[n numbers] × n], the coordinates x = Tz in which "margins" hold (optional)
//   "rho"       ρ of the homogeneous design (dV/dt = −ρ)                  (optional)
//   "rho1", "rho2", "Delta"   ϱ1, ϱ2, Δ of (LMI_imp_Rn)                  (optional)
//   "objective" the LMI objective used                                    (optional)
//   "margins"   {name: verified smallest eigenvalue}                      (optional)
//   "certificate"  what the margins are and in which coordinates          (optional)
//   "solver"    {"status": string, "code": int, "time_s": number}         (optional)
//   "control_bound"  √(K P⁻¹ Kᵀ), the a-priori bound |u| of the ILF law (written when P ≻ 0;
//               derived, not read back)
//   "plant"     the design in a linear plant's coordinates (written by `design … --A … --b …`;
//               not read back): {"A", "b", "T", "T_inv", "a", "beta", "cond_T", "residual",
//               "K_x" = K T, "P_x" = Tᵀ P T, "u_bound_ilf" = control_bound/|β|, "u_formula"}
#pragma once

#include <string>

#include "dhosmc/design/design.hpp"
#include "dhosmc/model/chain_form.hpp"

namespace dhosmc {

/// Pretty-printed JSON (full double precision, round-trips exactly).
std::string design_to_json_string(const Design& d);

/// A design in the coordinates of a linear plant ẋ = A x + b u (design/plant_transform.hpp):
/// z = T x, the chain's v = K D_r(V⁻¹) z applied as u = (v − aᵀ T x)/β, so
///   |u| ≤ u_bound_ilf + |aᵀ T x|/|β|,  u_bound_ilf = √(K P⁻¹ Kᵀ)/|β|
/// (the second term is the plant's own dynamics cancelled, state dependent).
struct PlantCoordinates {
  Matrix A;
  Vector b;
  ChainForm form;
  double residual = 0;  ///< chain_form_residual
  Vector K_x;           ///< (K T)ᵀ: the gain row acting on x (K on z = T x)
  Matrix P_x;           ///< Tᵀ P T: the unit level set of V in x
  double v_bound = 0;   ///< √(K P⁻¹ Kᵀ)
  double u_bound_ilf = 0;
};
/// InputError naming plant.A / plant.b (chain_form's refusals), or the order mismatch.
PlantCoordinates plant_coordinates(const Design& d, const Matrix& A, const Vector& b);

/// With the "plant" block.
std::string design_to_json_string(const Design& d, const PlantCoordinates& plant);

/// A matrix or vector given as a TOML/JSON array literal on the command line ("[[0, 1], [0, -20]]",
/// "[0, 50]"); InputError naming `key` (syntax, ragged rows, non-numbers, non-finite or
/// |x| > kMaxInputMagnitude entries).
Matrix parse_matrix_literal(const std::string& text, const std::string& key);
Vector parse_vector_literal(const std::string& text, const std::string& key);

/// Parses and validates; `source` names the origin in messages. expected_order −1 accepts any.
/// Throws InputError naming the source and the problem (malformed JSON, missing key, wrong type or
/// size, non-finite entry, asymmetric P, wrong order).
Design design_from_json_string(const std::string& text, const std::string& source,
                               int expected_order = -1);

/// Reads a design file (throws InputError if it cannot be read, is not a regular file or exceeds
/// kMaxInputFileBytes, then as design_from_json_string: every number finite with
/// |x| <= kMaxInputMagnitude, n an integer in 1..kMaxOrder checked before narrowing).
Design read_design_file(const std::string& path, int expected_order = -1);

}  // namespace dhosmc
