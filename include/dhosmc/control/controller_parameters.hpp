// The schema of a controller, in one table: every key of a [[controller]] table (and of its
// [controller.observer] sub-table, as "observer.<key>"), its type, range, the kinds it applies to,
// its default and how it is stored into a ControllerSpec. The TOML reader, the Python keyword
// arguments and the Octave parameter struct all go through it, so they accept and refuse alike;
// examples/README.md's key reference is generated from it.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "dhosmc/input.hpp"
#include "dhosmc/model/chain.hpp"

namespace dhosmc {

struct ControllerSpec;

enum class ControllerKind {
  kHosmc,            ///< ILF HOSMC of Theorem 1
  kDelayedHosmc,     ///< delayed HOSMC of Theorem 2
  kLinear,           ///< u = K y
  kSmc,              ///< u = −k sign(cᵀy)
  kSuperTwisting,    ///< super-twisting on σ = cᵀy
  kTwisting,         ///< twisting (n = 2)
  kQuasiContinuous,  ///< Levant's quasi-continuous controller (n ≤ 5)
};

/// Every kind, in the order of controller_kinds().
inline constexpr ControllerKind kControllerKinds[] = {
    ControllerKind::kHosmc,          ControllerKind::kDelayedHosmc,
    ControllerKind::kLinear,         ControllerKind::kSmc,
    ControllerKind::kSuperTwisting,  ControllerKind::kTwisting,
    ControllerKind::kQuasiContinuous};

/// The kind's name in files and messages: "hosmc", "delayed-hosmc", …
std::string_view to_string(ControllerKind kind);
std::optional<ControllerKind> parse_controller_kind(std::string_view name);
/// The same, or InputError "unknown kind "x" — did you mean "y"? (kinds: …)".
ControllerKind controller_kind(const std::string& name);

/// [controller.observer] kind: none (the controller uses y) or Levant's differentiator.
enum class ObserverKind { kNone, kLevant };
std::string_view to_string(ObserverKind kind);  ///< "" or "levant"

/// Whether `kind` accepts an observer (state-feedback laws; not smc, super-twisting, whose σ = cᵀy
/// is a measured output of relative degree one).
bool accepts_observer(ControllerKind kind);

enum class ParameterType {
  kNumber,   ///< double in `range`
  kInteger,  ///< int64 in lo..hi
  kVector,   ///< numbers, each in `range`
  kMatrix,   ///< square, each entry in `range`
  kChoice,   ///< one of `choices`
  kString,
  kDesign,  ///< front-end specific: the front-end turns its value into K and P (see the table)
};

/// "a number", "an integer", "an array of numbers", …: what a message says a key must be.
std::string_view expected_text(ParameterType type);

/// A value as a front-end hands it over, before the type and range check of set_parameter.
using ParameterValue = std::variant<double, std::int64_t, std::string, Vector, Matrix>;

struct ControllerParameter {
  std::string key;  ///< "chi", "observer.order", …
  ParameterType type = ParameterType::kNumber;
  NumberRange range;                  ///< kNumber, and the entries of kVector, kMatrix
  std::int64_t lo = 0, hi = 0;        ///< kInteger
  std::vector<std::string> choices;   ///< kChoice
  std::vector<ControllerKind> kinds;  ///< the kinds it applies to
  std::string doc;                    ///< one line
  std::string default_text;           ///< "" if required or without default
  ParameterValue example;             ///< a valid value (docs, tests)
  /// Stores a value already checked by set_parameter (nullptr for kDesign and kind).
  void (*store)(ControllerSpec&, const ParameterValue&) = nullptr;
  /// Kinds for which it is required, and why (the message's parenthesis).
  std::vector<ControllerKind> required_for;
  std::string required_note;
};

/// The table, in the order of the messages' key lists (name, kind, K, P, …, observer.*).
const std::vector<ControllerParameter>& controller_parameters();
/// nullptr if `key` is not in the table.
const ControllerParameter* find_controller_parameter(std::string_view key);
bool applies(const ControllerParameter& p, ControllerKind kind);

/// The keys of a [[controller]] table (observer.* as the one key "observer").
const std::vector<std::string>& controller_keys();
/// The keys of [controller.observer] (without "observer.").
const std::vector<std::string>& observer_keys();
/// The keys (besides name, kind) that apply to `kind`, "observer" standing for the sub-table.
std::vector<std::string> kind_keys(ControllerKind kind);

/// "" if `key` (a table key, or "observer") applies to `kind`, else the message why not.
std::string not_applicable(ControllerKind kind, const std::string& key);

/// The first required key missing from `given` (keys as in the table; "observer" or any
/// observer.* asks for observer.kind), as a message, or "".
std::string missing_parameter(ControllerKind kind, const std::vector<std::string>& given);

/// Checks `value` against the type and range of `key` and stores it; InputError naming `label`
/// (the key as the front-end shows it, e.g. "controller[0] \"delayed\": chi"). Not for kDesign.
void set_parameter(ControllerSpec& spec, const std::string& key, const ParameterValue& value,
                   const std::string& label);
inline void set_parameter(ControllerSpec& spec, const std::string& key,
                          const ParameterValue& value) {
  set_parameter(spec, key, value, key);
}

/// One test case for every front-end: a controller of `kind` from `params` (in order) with plant
/// order kCaseOrder and step kCaseStep, accepted if `error` is empty, else refused with a message
/// containing `error`. A kDesign value is the file name "design.json": each front-end puts its
/// own valid design there (a file, a dict, a struct).
struct ParameterCase {
  std::string name;  ///< "delayed-hosmc chi out of range", …
  std::string kind;
  std::vector<std::pair<std::string, ParameterValue>> params;
  std::string error;
};
inline constexpr int kCaseOrder = 2;
inline constexpr double kCaseStep = 5e-3;

/// Generated from the table: per kind and applicable key, a valid value, a value out of range
/// (where the range can be left) and one of the wrong type; per key, a kind it does not apply to.
std::vector<ParameterCase> controller_parameter_cases();

/// The controller-key reference of examples/README.md (Markdown), generated from the table.
std::string controller_parameters_markdown();

}  // namespace dhosmc
