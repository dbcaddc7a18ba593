#pragma once

#include <istream>
#include <string>
#include <vector>

#include "robot/gas/flux.hpp"

namespace we::gas {

/// One closure as CSV: a header `time_s,conc` (optionally `,h2o_ppm`),
/// then one row per sample; `scale` turns the file's units into the gas's
/// (1000 for ppm of a gas reported in ppb). `file` names the input in
/// messages. Throws ImportError naming the line and field.
Closure read_closure_csv(std::istream& in, const std::string& file, Gas gas, double scale);

/// `line` cut at `sep`, an empty last field kept.
std::vector<std::string> split_fields(const std::string& line, char sep);
/// A number (spaces and a trailing CR allowed around it); ImportError
/// "`where`: expected a number (got '...')" otherwise.
double parse_number(const std::string& text, const std::string& where);

}  // namespace we::gas
