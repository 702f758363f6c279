// The CPU a figure was measured on, printed next to every timing (README.md, "Conventions":
// results files carry the CPU).
#pragma once
#include <string>

namespace dem::io {

/// /proc/cpuinfo's "model name" with its cpu family and model numbers, e.g. "AMD EPYC (family 26,
/// model 2)" (some virtual machines give no more than the vendor's line); "unknown" without it.
std::string cpu_model();

}  // namespace dem::io
