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
#pragma once

#include <string>

#include "dhosmc/design/design.hpp"

namespace dhosmc {

/// Pretty-printed JSON (full double precision, round-trips exactly).
std::string design_to_json_string(const Design& d);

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
