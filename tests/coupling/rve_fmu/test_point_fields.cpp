// The RVE point's settings table (coupling/rve_fmu/point_fields.hpp) against the lab's case
// reader: every key a lab case gives its sample ([sample], [material], [numerics]) the point takes
// with the same range and default (save the point's own defaults, listed), and the point's case,
// built from the values, is the lab reader's case of the same values, field for field, bitwise.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <string>

#include "coupling/rve_fmu/point_fields.hpp"
#include "coupling/rve_fmu/rve_point.hpp"
#include "dem/config/run_case.hpp"
#include "dem/contact/sscm_parameters.hpp"
#include "dem/packing/parameters.hpp"
#include "dem/rve/run_spec.hpp"

namespace {

using sscm::rve_fmu::find_point_field;
using sscm::rve_fmu::kPointFields;
using sscm::rve_fmu::PointField;
using sscm::rve_fmu::PointRole;
using sscm::rve_fmu::PointSettings;

// Lab keys whose defaults are derived from other values (point_fields.hpp): the point takes them
// with the lab's range, and a sentinel outside it as the default.
const std::set<std::string> kDerivedDefaults = {"time_step_s", "auto_rate_stress_floor_MPa",
                                                "history_retention_um"};
// Lab keys whose default the point sets otherwise (rve_point.hpp, parameter namespace): the
// in-situ state within 0.1 % (the lab's 1 %).
// wall_ramp_steps is the strain steps' ramp there (500 time steps; the consolidation keeps the
// lab's 0); time_step_safety 0.7 of the critical estimate (the lab's 0.35); the consolidation with
// the affine flow (the lab's default for its targets cases is off) at max_inertial_number 1e-3 and
// up to 30 /s (the lab's 3e-4 and 10 /s).
const std::set<std::string> kPointDefaults = {
    "equilibrium_stress_tolerance", "wall_ramp_steps",  "time_step_safety", "affine_flow",
    "max_inertial_number",          "strain_rate_per_s"};

bool same_interval(const dem::Interval& a, const dem::Interval& b) {
  return a.lo == b.lo && a.hi == b.hi && a.lo_open == b.lo_open && a.hi_open == b.hi_open;
}

// Every lab parameter of [sample], [material] and [numerics] that a point's sample uses.
std::vector<const dem::Parameter*> lab_parameters() {
  namespace sample = dem::packing::parameter;
  std::vector<const dem::Parameter*> out = {&sample::porosity,    &sample::d_min_um, &sample::d_max_um,
                                            &sample::size_factor, &sample::seed,     &sample::density_kg_m3};
  for (const auto& e : dem::contact::kSscmParameters) out.push_back(e.paper);
  out.push_back(&dem::contact::sscm_parameter::shear_form);  // the lab's `shear`, by number
  for (const auto& f : dem::rve::kNumericsFields) out.push_back(f.parameter);
  return out;
}

TEST(PointFields, EveryLabKeyWithItsRangeAndDefault) {
  for (const dem::Parameter* lab : lab_parameters()) {
    SCOPED_TRACE(lab->name);
    const PointField* f = find_point_field(lab->name);
    ASSERT_NE(f, nullptr) << "a lab key the point does not take";
    EXPECT_TRUE(same_interval(f->field.parameter->range, lab->range));
    EXPECT_EQ(kDerivedDefaults.count(lab->name) != 0, !std::isnan(f->derived));
    if (kDerivedDefaults.count(lab->name))
      continue;  // its default: the sentinel (DerivedDefaultsAreSentinelsOutsideTheRange)
    if (kPointDefaults.count(lab->name))
      EXPECT_NE(f->field.parameter->default_value, lab->default_value) << "the same now: unlist it";
    else
      EXPECT_EQ(f->field.parameter->default_value, lab->default_value);
  }
}

// The lab's [material] history_retention_um has no Parameter (the case reader checks [0, inf)).
TEST(PointFields, RetentionHasTheLabReadersRange) {
  const PointField* f = find_point_field("history_retention_um");
  ASSERT_NE(f, nullptr);
  EXPECT_EQ(f->role, PointRole::material);
  EXPECT_TRUE(same_interval(f->field.parameter->range,
                            dem::Interval{0.0, std::numeric_limits<double>::infinity(), false, true}));
}

TEST(PointFields, DerivedDefaultsAreSentinelsOutsideTheRange) {
  std::set<std::string> derived;
  for (const PointField& f : kPointFields) {
    if (std::isnan(f.derived)) continue;
    SCOPED_TRACE(f.field.parameter->name);
    derived.insert(f.field.parameter->name);
    EXPECT_EQ(f.field.parameter->default_value, f.derived);
    EXPECT_TRUE(std::isnan(f.column_default));  // the column's default is the sentinel too
    EXPECT_FALSE(f.field.parameter->range.contains(f.derived));
    EXPECT_TRUE(std::isfinite(f.derived));  // an FMU start value
  }
  EXPECT_EQ(derived, kDerivedDefaults);
}

TEST(PointFields, SettingsDefaultsAreTheTables) {
  const PointSettings s;
  for (const PointField& f : kPointFields) {
    SCOPED_TRACE(f.field.parameter->name);
    EXPECT_EQ(f.field.get(s), f.field.parameter->default_value);
    if (std::isnan(f.derived)) {
      EXPECT_TRUE(f.field.parameter->range.contains(f.field.parameter->default_value));
    }
  }
  std::set<std::string> names;
  for (const PointField& f : kPointFields) EXPECT_TRUE(names.insert(f.field.parameter->name).second);
}

// The point's case as a lab case file with the same values: [sample] from default_case.toml,
// the settings under the lab's keys; a key at its derived default's sentinel is left out (the lab
// reader derives it).
std::string lab_text(const PointSettings& s) {
  toml::table root = toml::parse(sscm::rve_fmu::default_case_text());
  auto& sample = *root["sample"].as_table();
  auto& material = *root["material"].as_table();
  toml::table numerics;
  for (const PointField& f : kPointFields) {
    const char* name = f.field.parameter->name;
    const double v = f.field.get(s);
    if (sscm::rve_fmu::is_derived(f, v)) continue;
    const auto put = [&](toml::table& t, const char* key) {
      if (f.field.type() == dem::ValueType::boolean)
        t.insert_or_assign(key, v != 0.0);
      else if (f.field.type() == dem::ValueType::integer)
        t.insert_or_assign(key, static_cast<std::int64_t>(v));
      else
        t.insert_or_assign(key, v);
    };
    switch (f.role) {
      case PointRole::sample:
        put(sample, name);
        break;
      case PointRole::numerics:
        put(numerics, name);
        break;
      case PointRole::material:
        if (std::string(name) == "correlated_material" || std::string(name) == "shear_form") break;
        put(material, name);
        break;
      case PointRole::in_situ:
        if (std::string(name) == "porosity") put(sample, name);
        break;
      case PointRole::step:
      case PointRole::point:
        break;
    }
  }
  if (s.correlated_material) {
    for (const auto& e : dem::contact::kSscmParameters)
      if (e.table1) material.erase(e.paper->name);
    material.insert_or_assign("correlated", true);
  }
  material.insert_or_assign("shear", dem::to_string(static_cast<dem::ShearForm>(s.shear_form)));
  root.insert_or_assign("numerics", std::move(numerics));
  auto& protocol = *root["protocol"].as_table();
  protocol.insert_or_assign("initial_axial_MPa", s.sigma_v0_MPa);
  protocol.insert_or_assign("initial_lateral_MPa", s.sigma_h0_MPa);
  protocol.insert_or_assign("final_axial_MPa", s.sigma_v0_MPa + 32.0);
  std::ostringstream text;
  text << root;
  return text.str();
}

template <class T>
bool bitwise(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

void expect_same_case(const dem::rve::RunCase& a, const dem::rve::RunCase& b) {
  EXPECT_EQ(a.sample.porosity, b.sample.porosity);
  EXPECT_EQ(a.sample.d_min_m, b.sample.d_min_m);
  EXPECT_EQ(a.sample.d_max_m, b.sample.d_max_m);
  EXPECT_EQ(a.sample.box_m, b.sample.box_m);
  EXPECT_EQ(a.sample.seed, b.sample.seed);
  EXPECT_EQ(a.sample.density_kg_m3, b.sample.density_kg_m3);
  EXPECT_EQ(a.sample.relax_tolerance, b.sample.relax_tolerance);
  EXPECT_EQ(a.sample.relax_max_steps, b.sample.relax_max_steps);
  EXPECT_EQ(a.sample.name, b.sample.name);
  EXPECT_TRUE(bitwise(a.particle_law, b.particle_law));
  EXPECT_TRUE(bitwise(a.wall_law, b.wall_law));
  EXPECT_EQ(a.history_retention, b.history_retention);
  EXPECT_EQ(a.correlated_material, b.correlated_material);
  for (const auto& f : dem::rve::kNumericsFields) {
    SCOPED_TRACE(f.parameter->name);
    const double x = f.get(a.numerics), y = f.get(b.numerics);
    EXPECT_TRUE(std::memcmp(&x, &y, sizeof x) == 0) << x << " " << y;
  }
  EXPECT_EQ(a.numerics.auto_rate, b.numerics.auto_rate);
  EXPECT_EQ(a.protocol.type, b.protocol.type);
  EXPECT_EQ(a.protocol.initial_axial, b.protocol.initial_axial);
  EXPECT_EQ(a.protocol.initial_lateral, b.protocol.initial_lateral);
  EXPECT_EQ(a.protocol.final_axial, b.protocol.final_axial);
  EXPECT_EQ(a.protocol.increment, b.protocol.increment);
}

TEST(PointFields, PointCaseIsTheLabCaseOfTheSameValues) {
  // The defaults; then every sample, material and numerics value moved inside its range; then
  // the correlated material at an odd porosity (the column's classes).
  std::vector<PointSettings> cases(3);
  PointSettings& moved = cases[1];
  moved.material.E_g_GPa = 71.3;
  moved.material.T_c_um = 7.7;
  moved.material.mu = 0.41;
  moved.material.clay_reference_stress_MPa = 1.7;
  moved.d_min_um = 95.0;
  moved.d_max_um = 260.0;
  moved.size_factor = 0.37;
  moved.seed = 12;
  moved.density_kg_m3 = 2600.0;
  moved.sigma_v0_MPa = 41.3;
  moved.sigma_h0_MPa = 27.1;
  moved.shear_form = 0;
  for (const PointField& f : kPointFields) {
    if (f.role != PointRole::numerics || !std::isnan(f.derived)) continue;  // GivenDerivedKey...
    const double d = f.field.parameter->default_value;
    const dem::Interval& r = f.field.parameter->range;
    double v = f.field.type() == dem::ValueType::boolean   ? 1.0 - d
               : f.field.type() == dem::ValueType::integer ? d + 1.0
                                                           : d * 0.8;
    if (!r.contains(v)) v = d * 1.1;
    ASSERT_TRUE(r.contains(v)) << f.field.parameter->name;
    f.field.set(moved, v);
  }
  moved.skin_fraction = 0.35;  // holds the retention distance (T_c)
  cases[2].correlated_material = true;
  cases[2].porosity = 0.1834567891234567;
  cases[2].sigma_v0_MPa = 38.123456789012345;
  for (const PointSettings& s : cases) {
    const dem::rve::RunCase lab = dem::config::parse_run_case_text(lab_text(s), "lab.toml");
    expect_same_case(sscm::rve_fmu::consolidation_case(s), lab);
  }
}

// A derived-default key given a value reaches the case as the lab reader's does for the same
// key, and the point's case text (its cache key) holds it only then.
TEST(PointFields, GivenDerivedKeyIsTheLabsValue) {
  const std::string default_text = sscm::rve_fmu::consolidation_case(PointSettings{}).text;
  for (const std::string& key : kDerivedDefaults)
    EXPECT_EQ(default_text.find(key + " ="), std::string::npos) << key;
  std::vector<PointSettings> cases(6);
  cases[0].time_step_s = 2.5e-8;
  cases[1].auto_rate_stress_floor_MPa = 3.25;
  cases[2].auto_rate_stress_floor_MPa = 3.25;
  cases[2].affine_flow = true;  // the derived floor follows the flow; a given one does not
  cases[3].history_retention_um = 0.0;
  cases[4].history_retention_um = 5.5;
  cases[5].history_retention_um = 5.5;
  cases[5].correlated_material = true;
  cases[5].porosity = 0.2;
  const dem::rve::RunCase plain = sscm::rve_fmu::consolidation_case(PointSettings{});
  for (const PointSettings& s : cases) {
    const dem::rve::RunCase point = sscm::rve_fmu::consolidation_case(s);
    const dem::rve::RunCase lab = dem::config::parse_run_case_text(lab_text(s), "lab.toml");
    expect_same_case(point, lab);
    EXPECT_NE(point.text, default_text);
  }
  EXPECT_EQ(sscm::rve_fmu::consolidation_case(cases[0]).numerics.time_step, std::optional<double>(2.5e-8));
  EXPECT_FALSE(plain.numerics.time_step);
  EXPECT_EQ(sscm::rve_fmu::consolidation_case(cases[1]).numerics.auto_rate_stress_floor, 3.25e6);
  EXPECT_EQ(sscm::rve_fmu::consolidation_case(cases[3]).history_retention, 0.0);
  EXPECT_EQ(plain.history_retention, std::max(0.0, PointSettings{}.material.T_c_um) * 1e-6);
  EXPECT_NE(plain.history_retention, 0.0);
}

// A value of a derived-default key below its range (save the sentinel) is refused, naming it.
TEST(PointFields, DerivedKeyBelowItsRangeNamesTheKey) {
  for (const PointField& f : kPointFields) {
    if (std::isnan(f.derived)) continue;
    for (const double v : {-0.5, -2.0}) {
      PointSettings s;
      f.field.set(s, v);
      if (sscm::rve_fmu::is_derived(f, v)) continue;
      try {
        (void)sscm::rve_fmu::consolidation_case(s);
        ADD_FAILURE() << f.field.parameter->name << " = " << v << " accepted";
      } catch (const dem::config::CaseError& e) {
        EXPECT_NE(std::string(e.what()).find(f.field.parameter->name), std::string::npos) << e.what();
      }
    }
  }
}

TEST(PointFields, BadSettingNamesTheKey) {
  for (const PointField& f : kPointFields) {
    const dem::Interval& r = f.field.parameter->range;
    if (f.field.type() == dem::ValueType::boolean || f.role == PointRole::point || !std::isfinite(r.hi))
      continue;
    PointSettings s;
    f.field.set(s, r.hi + (f.field.type() == dem::ValueType::integer ? 1.0 : r.hi));
    try {
      (void)sscm::rve_fmu::consolidation_case(s);
      ADD_FAILURE() << f.field.parameter->name << " above its range accepted";
    } catch (const dem::config::CaseError& e) {
      EXPECT_NE(std::string(e.what()).find(f.field.parameter->name), std::string::npos) << e.what();
    }
  }
}

}  // namespace
