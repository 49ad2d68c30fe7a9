// The report of `sltune verify`: verify.json (for tools: every worst plant with its parameters
// and its values, the certificate) and verify.md (for people: the same as tables, and what the
// certificate's bound assumes).
#pragma once

#include <string>

#include "sltune/eval/verify.hpp"

namespace sltune::io {

std::string verification_json(const eval::Verification& v);
std::string verification_markdown(const eval::Verification& v);
/// What `sltune verify` prints without --tables: the search's size, and per set whether a
/// diverging plant was found and the certificate's worst (case, mode).
std::string verification_summary(const eval::Verification& v);
/// A plant of the box for people, "m1 0.9, m3 1.2" (`sep` between a name and its value): every
/// parameter of a box of up to six; of a larger one the six farthest from the controller's model
/// (relative to their range, farthest first) and how many more are off it.
std::string box_point_text(const eval::Verification& v, const eval::BoxPoint& p,
                           const std::string& sep = " ");

}  // namespace sltune::io
