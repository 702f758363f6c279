// The model-side half of the FMI 2.0 contract (model.hpp): the Values store addressed by value
// reference, and the guid, a 128-bit hash of a canonical text of the model table (identifier,
// version, every variable's fields), so that the guid changes whenever the interface does and
// the XML generator and the shared object always agree on it.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "coupling/fmi2/model.hpp"
#include "dem/common/hash.hpp"

namespace sscm::fmi {

Values::Values(std::span<const Variable> vars) : vars_(vars) {
  value_.reserve(vars.size());
  sorted_.reserve(vars.size());
  for (std::size_t i = 0; i < vars.size(); ++i) {
    value_.push_back(vars[i].start);
    sorted_.emplace_back(vars[i].vr, i);
  }
  std::sort(sorted_.begin(), sorted_.end());
  for (std::size_t i = 1; i < sorted_.size(); ++i)
    if (sorted_[i].first == sorted_[i - 1].first)
      throw std::logic_error("variable table: value reference " + std::to_string(sorted_[i].first) +
                             " is used twice");
}

std::size_t Values::index(std::uint32_t vr) const {
  auto it = std::lower_bound(sorted_.begin(), sorted_.end(), std::pair<std::uint32_t, std::size_t>{vr, 0});
  if (it == sorted_.end() || it->first != vr)
    throw std::out_of_range("unknown value reference " + std::to_string(vr));
  return it->second;
}

namespace {

// Shortest text that reads back to the same double (so the canonical text is exact).
std::string number_text(double x) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// SplitMix64 finaliser: spreads the FNV state over all 64 bits.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

std::string model_guid(const ModelInfo& info) {
  std::string text = "sscm-fmi2\n";
  text += std::string(info.model_identifier) + "\n" + info.version + "\n";
  for (const Variable& v : info.variables) {
    text += std::to_string(v.vr) + "|" + v.name + "|" + std::to_string(static_cast<int>(v.type)) + "|" +
            std::to_string(static_cast<int>(v.causality)) + "|" +
            std::to_string(static_cast<int>(v.variability)) + "|" +
            std::to_string(static_cast<int>(v.initial)) + "|" + number_text(v.start) + "|" + v.unit + "|" +
            number_text(v.min) + "|" + number_text(v.max) + "\n";
  }
  // Two independent passes (different offset bases), each finalised.
  const std::uint64_t a = mix(dem::common::fnv1a(text));
  const std::uint64_t b = mix(dem::common::fnv1a(text, 0x84222325cbf29ce4ULL) ^ a);
  char buf[40];
  std::snprintf(buf, sizeof buf, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(a >> 32),
                static_cast<unsigned>((a >> 16) & 0xffff), static_cast<unsigned>(a & 0xffff),
                static_cast<unsigned>(b >> 48), static_cast<unsigned long long>(b & 0xffffffffffffULL));
  return buf;
}

}  // namespace sscm::fmi

namespace sscm::fmi {

Initial effective_initial(const Variable& v) {
  if (v.initial != Initial::none) return v.initial;
  switch (v.causality) {
    case Causality::parameter:
      return Initial::exact;
    case Causality::input:
      return Initial::none;
    case Causality::calculated_parameter:
      return Initial::calculated;
    case Causality::output:
    case Causality::local:
      return v.variability == Variability::constant ? Initial::exact : Initial::calculated;
  }
  return Initial::calculated;
}

bool has_start(const Variable& v) {
  const Initial i = effective_initial(v);
  return v.causality == Causality::input || i == Initial::exact || i == Initial::approx;
}

void check_model_info(const ModelInfo& info) {
  auto fail = [](const Variable& v, const std::string& why) {
    throw std::logic_error(std::string("variable ") + v.name + ": " + why);
  };
  Values check_vrs(info.variables);  // throws on a duplicate value reference
  for (std::size_t i = 0; i < info.variables.size(); ++i) {
    const Variable& v = info.variables[i];
    if (v.name == nullptr || *v.name == '\0') throw std::logic_error("variable without a name");
    for (std::size_t j = 0; j < i; ++j)
      if (std::string(info.variables[j].name) == v.name) fail(v, "name used twice");
    const Causality c = v.causality;
    const Variability va = v.variability;
    const bool fixed_or_tunable = va == Variability::fixed || va == Variability::tunable;
    const bool discrete_or_continuous = va == Variability::discrete || va == Variability::continuous;
    if ((c == Causality::parameter || c == Causality::calculated_parameter) && !fixed_or_tunable)
      fail(v, "a (calculated) parameter must be fixed or tunable");
    if (c == Causality::input && !discrete_or_continuous) fail(v, "an input must be discrete or continuous");
    if (c == Causality::output && fixed_or_tunable) fail(v, "an output cannot be fixed or tunable");
    if (va == Variability::continuous && v.type != Type::real)
      fail(v, "only Real variables can be continuous");
    const Initial in = v.initial;
    bool ok = true;
    switch (c) {
      case Causality::parameter:
        ok = in == Initial::none || in == Initial::exact;
        break;
      case Causality::calculated_parameter:
        ok = in == Initial::none || in == Initial::approx || in == Initial::calculated;
        break;
      case Causality::input:
        ok = in == Initial::none;
        break;
      case Causality::output:
      case Causality::local:
        if (va == Variability::constant)
          ok = in == Initial::none || in == Initial::exact;
        else if (fixed_or_tunable)
          ok = in != Initial::exact;
        break;
    }
    if (!ok) fail(v, "initial not allowed for this causality and variability");
    if (has_start(v) && ((!std::isnan(v.min) && v.start < v.min) || (!std::isnan(v.max) && v.start > v.max)))
      fail(v, "start outside [min, max]");
    if (has_start(v) && v.type != Type::real && v.start != std::trunc(v.start)) fail(v, "non-integer start");
  }
}

}  // namespace sscm::fmi
