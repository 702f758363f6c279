// sscm-fmu-run: a short FMI 2.0 Co-Simulation master. Loads an FMU (sscm_rve, sscm_linear,
// sscm_rticm, or any FMU with a Real input eps_zz), sets parameters, initialises, and steps it
// through a list of eps_zz targets, one communication step each (time step --dt seconds).
// Runs on the MaterialPoint interface (coupling/points/fmu_point.hpp): a refused trial is
// retried in halves (up to --max-halvings) from the committed state, as the column does. Writes a CSV of
// every Real and Integer output per step, atomically (complete or not at all; a run that stops
// early keeps its rows and ends with a "# stopped: REASON" line). Every error, bad input or a
// failed write, is one line on stderr and exit status 1.
//
//   sscm-fmu-run build/fmu/sscm_rve.fmu --eps 1e-4,2e-4,5e-4 --out run.csv
//   sscm-fmu-run build/fmu/sscm_rve.fmu --eps-file strains.csv --set porosity=0.25 --out run.csv
//     (strains.csv: a header line, then the targets in a column eps_zz or the first column)
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "coupling/importer/fmu.hpp"
#include "coupling/points/fmu_point.hpp"
#include "dem/io/atomic_file.hpp"
#include "dem/io/csv.hpp"

namespace {

using sscm::importer::Causality;
using sscm::importer::Fmu;
using sscm::importer::VariableType;

// A comma-separated list of numbers, each finite; an empty list or an empty item is refused
// (a doubled comma is a typo, not a value). `what` heads the message ("--eps", "--set porosity").
std::vector<double> parse_list(const std::string& text, const std::string& what) {
  if (text.find_first_not_of(" \t") == std::string::npos)
    throw std::runtime_error(fmt::format("{}: no value given", what));
  std::vector<double> v;
  std::size_t start = 0;
  for (int item_number = 1;; ++item_number) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    std::string item = text.substr(start, comma - start);
    const auto b = item.find_first_not_of(" \t");
    item = b == std::string::npos ? std::string() : item.substr(b, item.find_last_not_of(" \t") - b + 1);
    if (item.empty())
      throw std::runtime_error(fmt::format("{}: '{}': item {} is empty", what, text, item_number));
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || !std::isfinite(x))
      throw std::runtime_error(fmt::format("{}: '{}' is not a finite number", what, item));
    v.push_back(x);
    if (comma == text.size()) break;
    start = comma + 1;
  }
  return v;
}

// The value of `--set NAME=VALUE` for a parameter of type `type`: one finite number; for an
// Integer parameter an integer in the 32-bit range, for a Boolean 0 or 1 (or true / false).
// Refused rather than rounded: the FMU would otherwise run with a value nobody asked for.
double parameter_value(const std::string& name, const std::string& text, VariableType type) {
  const std::string what = "--set " + name;
  if (type == VariableType::boolean) {
    if (text == "true") return 1.0;
    if (text == "false") return 0.0;
  }
  const std::vector<double> values = parse_list(text, what);
  if (values.size() != 1)
    throw std::runtime_error(fmt::format("{}: '{}' holds {} values; give one", what, text, values.size()));
  const double x = values.front();
  if (type == VariableType::integer && !sscm::importer::holds_exactly(type, x))
    throw std::runtime_error(
        fmt::format("{}: {} is an Integer parameter; '{}' is not a 32-bit integer", what, name, text));
  if (type == VariableType::boolean && !sscm::importer::holds_exactly(type, x))
    throw std::runtime_error(
        fmt::format("{}: {} is a Boolean parameter; '{}' is not 0, 1, true or false", what, name, text));
  return x;
}

// The eps_zz targets of a CSV with a header line (dem::io::read_csv): the column eps_zz, else the
// first column; '#' comment lines are skipped.
std::vector<double> read_eps_file(const std::string& path) {
  dem::io::CsvTable t;
  try {
    t = dem::io::read_csv(path);
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("--eps-file {}", e.what()));
  }
  const int c = std::max(0, t.column("eps_zz"));
  std::vector<double> v;
  for (const auto& row : t.rows) {
    const auto x = parse_list(row.fields[static_cast<std::size_t>(c)],
                              fmt::format("--eps-file {} line {}", path, row.line));
    v.insert(v.end(), x.begin(), x.end());
  }
  if (v.empty()) throw std::runtime_error(fmt::format("--eps-file {}: no strains in it", path));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Step an FMI 2.0 Co-Simulation FMU through eps_zz targets (sscm's short master)"};
  std::string fmu_path, eps_file, out = "fmu_run.csv";
  std::vector<std::string> eps_texts;
  std::vector<std::string> sets;
  double dt = 1.0;
  int max_halvings = 4;
  bool verbose = false;
  app.add_option("fmu", fmu_path, "the .fmu file (or an unpacked FMU folder)")->required();
  app.add_option("--eps", eps_texts,
                 "comma-separated eps_zz targets (strain from the in-situ state, shortening positive)")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--eps-file", eps_file,
                 "CSV of eps_zz targets with a header line (column eps_zz, else the first)");
  app.add_option("--set", sets, "parameter NAME=VALUE before initialisation (repeatable)");
  app.add_option("--dt", dt, "communication step size, s (> 0)")->check(CLI::PositiveNumber);
  app.add_option("--max-halvings", max_halvings, "retries of a discarded step in halves")
      ->check(CLI::Range(0, 20));
  app.add_option("--out", out, "CSV of the outputs per step");
  app.add_flag("--verbose", verbose, "print the FMU's log lines");
  CLI11_PARSE(app, argc, argv);

  try {
    if (eps_texts.empty() == eps_file.empty())
      throw std::runtime_error("give exactly one of --eps and --eps-file");
    std::vector<double> eps_list;
    for (const auto& text : eps_texts) {
      const std::vector<double> items = parse_list(text, "--eps");
      eps_list.insert(eps_list.end(), items.begin(), items.end());
    }
    const std::vector<double> targets = eps_file.empty() ? eps_list : read_eps_file(eps_file);
    const auto fmu = Fmu::open(fmu_path);
    const auto& md = fmu->model_description();
    sscm::coupling::FmuMaterialPoint::Parameters parameters;
    for (const auto& s : sets) {
      const auto eq = s.find('=');
      if (eq == std::string::npos) throw std::runtime_error(fmt::format("--set {}: want NAME=VALUE", s));
      const std::string name = s.substr(0, eq);
      const auto* var = md.find(name);
      if (!var || var->causality != Causality::parameter)
        throw std::runtime_error(fmt::format("--set {}: {} is not a parameter of {} (parameters: {})", s,
                                             name, md.model_name,
                                             fmt::join(md.names_with(Causality::parameter), ", ")));
      parameters.emplace_back(name, parameter_value(name, s.substr(eq + 1), var->type));
    }
    std::vector<std::string> reals, ints;
    for (const auto& v : md.variables) {
      if (v.causality != Causality::output) continue;
      if (v.type == VariableType::real)
        reals.push_back(v.name);
      else if (v.type == VariableType::integer)
        ints.push_back(v.name);
    }
    // Written aside and renamed into place when complete (dem/io/atomic_file.hpp): every write
    // is checked, so a full disk or --out /dev/full is an error, never a CSV cut mid-row.
    dem::io::AtomicFile csv(out);
    std::string header = fmt::format("# sscm-fmu-run {} ({}, guid {})\n", fmu_path, md.model_name, md.guid);
    for (const auto& s : sets) header += "# --set " + s + "\n";
    header += "step,time_s,eps_zz_target,wall_seconds";
    for (const auto& n : reals) header += "," + n;
    for (const auto& n : ints) header += "," + n;
    header += "\n";
    csv.write(header);
    const auto t_init = std::chrono::steady_clock::now();
    fmt::print("{}: initialising (consolidation to the in-situ state, or its cached copy)\n", md.model_name);
    std::fflush(stdout);
    sscm::coupling::FmuPointOptions options;
    options.verbose = verbose;
    sscm::coupling::FmuMaterialPoint point(fmu, "sscm-fmu-run", parameters, options);
    // After a commit the instance sits at the committed state: its outputs are the CSV row.
    auto row = [&](int k, double target, double secs) {
      const auto& c = point.instance();
      std::string line = fmt::format("{},{:.17g},{:.17g},{:.6g}", k, point.committed_time(), target, secs);
      for (const auto& n : reals) line += fmt::format(",{:.17g}", c.get_real(n));
      for (const auto& n : ints) line += fmt::format(",{}", c.get_integer(n));
      csv.write(line + "\n");
    };
    const double init_secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_init).count();
    fmt::print("initialised in {:.1f} s; sigma_zz = {:.4f} MPa\n", init_secs,
               point.committed().response.sigma_v_Pa * 1e-6);
    // A run that stops (a refused or failed step) keeps the rows it made, with the reason as
    // the last line; a write error keeps nothing.
    try {
      row(0, 0.0, init_secs);
      for (std::size_t k = 0; k < targets.size(); ++k) {
        const auto t0 = std::chrono::steady_clock::now();
        // A refused increment is cut in halves (a trial leaves the committed state alone, so
        // there is nothing to roll back); a material failure stops the run.
        std::vector<double> pending{targets[k]};
        int halvings = 0;
        while (!pending.empty()) {
          const double goal = pending.back();
          const double h = dt / std::pow(2.0, halvings);
          const sscm::coupling::Trial& r = point.trial(goal, h);
          if (r.ok()) {
            point.commit(goal, h);
            pending.pop_back();
            continue;
          }
          const std::string why = r.reason.empty() ? "(no reason logged)" : r.reason;
          if (r.refusal == sscm::coupling::Refusal::material_failure)
            throw std::runtime_error(
                fmt::format("step {} to eps_zz = {:.6g}: material failure: {}", k + 1, goal, why));
          if (++halvings > max_halvings)
            throw std::runtime_error(fmt::format("step {} to eps_zz = {:.6g} refused after {} halvings: {}",
                                                 k + 1, targets[k], max_halvings, why));
          fmt::print("  step {} refused ({}); retrying in halves\n", k + 1, why);
          pending.push_back(0.5 * (point.committed_eps() + goal));
        }
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        row(static_cast<int>(k + 1), targets[k], secs);
        const auto& resp = point.committed().response;
        fmt::print("[{}/{}] eps_zz = {:.6e}: sigma_zz = {:.4f} MPa, sigma_xx = {:.4f} MPa ({:.1f} s)\n",
                   k + 1, targets.size(),
                   md.find("eps_zz_actual") ? point.instance().get_real("eps_zz_actual") : targets[k],
                   resp.sigma_v_Pa * 1e-6, point.instance().get_real("sigma_xx_MPa"), secs);
        std::fflush(stdout);
      }
    } catch (const dem::io::WriteError&) {
      throw;
    } catch (const std::exception& e) {
      std::string why = e.what();
      std::replace(why.begin(), why.end(), '\n', ' ');
      csv.write("# stopped: " + why + "\n");
      csv.commit();
      throw;
    }
    csv.commit();
    point.instance().terminate();
    fmt::print("-> {}\n", out);
    return 0;
  } catch (const std::exception& e) {
    std::string why = e.what();
    std::replace(why.begin(), why.end(), '\n', ' ');  // one line, whatever the FMU logged
    std::cerr << "sscm-fmu-run: " << why << "\n";
    return 1;
  }
}
