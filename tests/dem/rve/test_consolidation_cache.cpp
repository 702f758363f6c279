// The consolidated-state cache of sscm-rve run (dem/rve/consolidation_cache.hpp): its key changes
// with whatever the consolidated state depends on and with nothing after it; a saved file is used
// only under its own key and refused when damaged; and a protocol run from a restored state gives
// bitwise the results of the uninterrupted run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "dem/common/binary.hpp"
#include "dem/rve/consolidation_cache.hpp"
#include "dem/rve/protocol.hpp"
#include "dem/rve/rve.hpp"
#include "small_case.hpp"

namespace dem::rve {
namespace {

namespace fs = std::filesystem;

RunCase triaxial_case() {
  RunCase rc = small_case(2, 1.0);
  rc.protocol.type = ProtocolType::triaxial;
  rc.protocol.confining = 10e6;
  rc.protocol.stop = Protocol::Stop::strain;
  rc.protocol.max_axial_strain = 0.002;
  return rc;
}

std::string key_of(const RunCase& rc) {
  const auto c = consolidation_stage(rc.protocol);
  return consolidation_key(rc, c->target, c->name);
}

TEST(ConsolidationCache, KeyFollowsWhatTheStateDependsOn) {
  const RunCase base = triaxial_case();
  const std::string key = key_of(base);
  RunCase later = base;  // what happens after the consolidation: same key
  later.protocol.max_axial_strain = 0.05;
  later.protocol.cyclic = true;
  later.protocol.stop = Protocol::Stop::past_peak;
  EXPECT_EQ(key_of(later), key);
  const std::pair<const char*, std::function<void(RunCase&)>> changes[] = {
      {"confining", [](RunCase& c) { c.protocol.confining = 20e6; }},
      {"max_inertial_number", [](RunCase& c) { c.numerics.max_inertial_number *= 2.0; }},
      {"stress floor", [](RunCase& c) { c.numerics.auto_rate_stress_floor = 1e6; }},
      {"threads (results are bitwise per thread count)", [](RunCase& c) { c.numerics.threads = 2; }},
      {"friction", [](RunCase& c) { c.particle_law.mu = 0.31; }},
      {"seed", [](RunCase& c) { c.sample.seed = 3; }},
      {"history retention", [](RunCase& c) { c.history_retention = 1e-6; }},
      {"protocol (cycles start at 5 MPa)",
       [](RunCase& c) { c.protocol.type = ProtocolType::hydrostatic_cycles; }},
  };
  for (const auto& [what, change] : changes) {
    RunCase c = base;
    change(c);
    EXPECT_NE(key_of(c), key) << what;
  }
  Protocol targets;
  targets.type = ProtocolType::targets;
  EXPECT_FALSE(consolidation_stage(targets).has_value());
}

TEST(ConsolidationCache, FileIsUsedOnlyUnderItsKeyAndNeverWhenDamaged) {
  const fs::path dir = fs::temp_directory_path() / ("sscm_cache_test_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string key = "a key\nwith lines\n";
  const std::vector<std::byte> state{std::byte{1}, std::byte{2}, std::byte{255}};
  const fs::path file = consolidation_file(dir, key);
  EXPECT_FALSE(load_consolidated(file, key).has_value());  // nothing yet
  store_consolidated(file, key, state);
  const auto back = load_consolidated(file, key);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, state);
  EXPECT_FALSE(load_consolidated(file, key + " ").has_value()) << "another key";
  // Every truncation is refused with the file named (never handed to the RVE).
  const auto size = fs::file_size(file);
  for (std::uintmax_t n = 0; n < size; ++n) {
    fs::copy_file(file, dir / "cut", fs::copy_options::overwrite_existing);
    fs::resize_file(dir / "cut", n);
    EXPECT_THROW(load_consolidated(dir / "cut", key), std::runtime_error) << n << " bytes";
  }
  // Every flipped byte is refused as damage, with a message naming the file.
  std::vector<char> bytes(size);
  std::ifstream(file, std::ios::binary).read(bytes.data(), static_cast<std::streamsize>(size));
  for (std::size_t k = 0; k < bytes.size(); ++k) {
    std::vector<char> bad = bytes;
    bad[k] = static_cast<char>(bad[k] ^ 0x10);
    std::ofstream(dir / "flipped", std::ios::binary)
        .write(bad.data(), static_cast<std::streamsize>(bad.size()));
    try {
      (void)load_consolidated(dir / "flipped", key);
      ADD_FAILURE() << "byte " << k << " flipped and accepted";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find((dir / "flipped").string()), std::string::npos) << what;
      // The tag bytes name another kind (or format); every other byte is caught by the checksum.
      if (k >= 8) {
        EXPECT_NE(what.find("damaged (checksum mismatch)"), std::string::npos) << what;
      }
    }
  }
  fs::remove_all(dir);
}

// A file of the format before the checksum (tag "SCMSCON1" in its byte order, key, state, tag) is
// refused with a message that says it is an older format.
TEST(ConsolidationCache, OlderFormatIsRefusedAsSuch) {
  const fs::path dir = fs::temp_directory_path() / ("sscm_cache_old_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string key = "k";
  common::ByteWriter w;
  w.tag(0x314e4f43534d4353ull);
  w.put_string(key);
  w.put_bytes(std::vector<std::byte>(3, std::byte{7}));
  w.tag(0x314e4f43534d4353ull);
  const auto& b = w.bytes();
  std::ofstream(dir / "old.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  try {
    (void)load_consolidated(dir / "old.bin", key);
    ADD_FAILURE() << "an old-format file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("older format"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(ConsolidationCache, RunFromTheSavedStateIsBitwiseTheUninterruptedRun) {
  const RunCase rc = triaxial_case();
  std::vector<std::byte> saved;
  Rve whole(rc);
  whole.record(true);
  ConsolidationHooks save;
  save.after_consolidation = [&](const Rve& r) { saved = r.save_state(); };
  const ProtocolResult a = run_protocol(whole, save);
  ASSERT_EQ(a.status, Status::ok) << a.failed_stage;
  ASSERT_FALSE(saved.empty());

  const auto restored = Rve::restore(rc, saved);
  ConsolidationHooks skip;
  skip.already_consolidated = true;
  const ProtocolResult b = run_protocol(*restored, skip);
  ASSERT_EQ(b.status, Status::ok) << b.failed_stage;
  const auto& ta = std::get<TriaxialResult>(a.results);
  const auto& tb = std::get<TriaxialResult>(b.results);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(ta.max_differential_stress_MPa),
            std::bit_cast<std::uint64_t>(tb.max_differential_stress_MPa));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(ta.final_axial_strain),
            std::bit_cast<std::uint64_t>(tb.final_axial_strain));
  EXPECT_EQ(whole.state().steps, restored->state().steps);
  EXPECT_EQ(whole.particle_steps(), restored->particle_steps());
  EXPECT_EQ(whole.stage_names(), restored->stage_names());
  const io::Series& ca = whole.curves();
  const io::Series& cb = restored->curves();
  ASSERT_EQ(ca.rows(), cb.rows());
  for (std::size_t c = 0; c < ca.columns.size(); ++c)
    for (std::size_t k = 0; k < ca.rows(); ++k)
      ASSERT_EQ(std::bit_cast<std::uint64_t>(ca.columns[c][k]),
                std::bit_cast<std::uint64_t>(cb.columns[c][k]))
          << ca.names[c] << " row " << k;
  // A restored RVE that did not run the stage is refused, not silently taken as consolidated.
  Rve fresh(rc);
  EXPECT_THROW(run_protocol(fresh, skip), std::logic_error);
}

}  // namespace
}  // namespace dem::rve
