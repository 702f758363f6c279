// SnapshotWriter: HDF5 particle snapshots with an XDMF 3 sidecar; see snapshot.hpp.
#include "dem/io/snapshot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string_view>

#include "dem/io/atomic_file.hpp"
#include "dem/io/h5.hpp"

namespace dem::io {

namespace {

void require_length(std::size_t actual, std::size_t expected, std::string_view field) {
  if (actual != expected) {
    throw std::invalid_argument(
        fmt::format("ParticleSnapshot: {} has {} entries but id has {}; every field needs one per particle",
                    field, actual, expected));
  }
}

void validate(const ParticleSnapshot& snapshot) {
  const std::size_t count = snapshot.id.size();
  require_length(snapshot.x.size(), count, "x");
  require_length(snapshot.y.size(), count, "y");
  require_length(snapshot.z.size(), count, "z");
  require_length(snapshot.radius.size(), count, "radius");
  require_length(snapshot.vx.size(), count, "vx");
  require_length(snapshot.vy.size(), count, "vy");
  require_length(snapshot.vz.size(), count, "vz");
  require_length(snapshot.force_magnitude.size(), count, "force_magnitude");
  if (!std::isfinite(snapshot.time_s)) {
    throw std::invalid_argument(
        fmt::format("ParticleSnapshot: time_s must be finite; got {}", snapshot.time_s));
  }
}

// (a, b, c) -> a0 b0 c0 a1 b1 c1 ...: the N x 3 row-major layout XDMF's XYZ expects.
std::vector<double> interleave(const std::vector<double>& a, const std::vector<double>& b,
                               const std::vector<double>& c) {
  std::vector<double> rows(3 * a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    rows[3 * i] = a[i];
    rows[3 * i + 1] = b[i];
    rows[3 * i + 2] = c[i];
  }
  return rows;
}

std::string xml_escaped(std::string_view text) {
  std::string escaped;
  for (const char character : text) {
    switch (character) {
      case '&':
        escaped += "&amp;";
        break;
      case '<':
        escaped += "&lt;";
        break;
      case '>':
        escaped += "&gt;";
        break;
      case '"':
        escaped += "&quot;";
        break;
      case '\'':
        escaped += "&apos;";
        break;
      default:
        escaped += character;
    }
  }
  return escaped;
}

constexpr std::string_view snapshots_group = "/snapshots";
constexpr std::string_view vertex_index_group = "/xdmf";

}  // namespace

SnapshotWriter::SnapshotWriter(std::filesystem::path h5_path)
    : h5_path_(std::move(h5_path)),
      xdmf_path_(std::filesystem::path(h5_path_).replace_extension(".xdmf")),
      file_(std::make_unique<H5File>(H5File::create_atomic(h5_path_))) {
  file_->write_attribute("/", "format", "sscm particle snapshots");
  file_->write_attribute("/", "xdmf_sidecar", xdmf_path_.filename().string());
  file_->write_attribute(snapshots_group, "layout",
                         "one group per snapshot: position (N x 3, m), radius (N, m), velocity "
                         "(N x 3, m/s), force_magnitude (N, N), id (N); attribute time_s (s)");
  // A sidecar left by an earlier run would point at snapshots that no longer exist.
  std::filesystem::remove(xdmf_path_);
  file_->commit();
}

SnapshotWriter::~SnapshotWriter() = default;
SnapshotWriter::SnapshotWriter(SnapshotWriter&&) noexcept = default;

void SnapshotWriter::append(const ParticleSnapshot& snapshot) {
  validate(snapshot);
  const std::size_t count = snapshot.id.size();
  const std::string group_name = fmt::format("{:06d}", snapshots_.size());
  const std::string group_path = fmt::format("{}/{}", snapshots_group, group_name);

  H5File& file = *file_;
  file.write_array(group_path, "position", interleave(snapshot.x, snapshot.y, snapshot.z), {count, 3}, "m");
  file.write_array(group_path, "radius", snapshot.radius, {count}, "m");
  file.write_array(group_path, "velocity", interleave(snapshot.vx, snapshot.vy, snapshot.vz), {count, 3},
                   "m/s");
  file.write_array(group_path, "force_magnitude", snapshot.force_magnitude, {count}, "N");
  file.write_array(group_path, "id", snapshot.id, {count}, "");
  file.write_attribute(group_path, "time_s", snapshot.time_s);
  file.write_attribute(group_path, "particle_count", count);
  if (count > vertex_index_count_) {
    std::vector<std::int64_t> vertex_index(count);
    std::iota(vertex_index.begin(), vertex_index.end(), std::int64_t{0});
    file.write_array(vertex_index_group, "vertex_index", vertex_index, {count}, "");
    file.write_attribute(fmt::format("{}/vertex_index", vertex_index_group), "purpose",
                         "0..M-1: Polyvertex connectivity for the XDMF sidecar, M = largest particle count");
  }
  file.commit();

  vertex_index_count_ = std::max(vertex_index_count_, count);
  snapshots_.push_back({group_name, snapshot.time_s, count});
  write_xdmf();
}

void SnapshotWriter::write_xdmf() const {
  const std::string h5_name = xml_escaped(h5_path_.filename().string());
  fmt::memory_buffer xml;
  auto out = std::back_inserter(xml);
  fmt::format_to(out,
                 "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
                 "<Xdmf xmlns:xi=\"http://www.w3.org/2001/XInclude\" Version=\"3.0\">\n"
                 "  <Domain>\n"
                 "    <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n");
  for (const auto& entry : snapshots_) {
    if (entry.particle_count == 0) {
      continue;
    }
    const std::size_t n = entry.particle_count;
    const std::string heavy = fmt::format("{}:{}/{}", h5_name, snapshots_group, entry.group_name);
    auto data_item = [&](std::string_view dims, std::string_view number_type, std::string_view dataset) {
      return fmt::format(
          "<DataItem Dimensions=\"{}\" NumberType=\"{}\" Precision=\"8\" Format=\"HDF\">{}/{}</DataItem>",
          dims, number_type, heavy, dataset);
    };
    const std::string vector_dims = fmt::format("{} 3", n);
    const std::string scalar_dims = fmt::format("{}", n);
    fmt::format_to(
        out,
        "      <Grid Name=\"snapshot_{0}\" GridType=\"Uniform\">\n"
        "        <Time Value=\"{1}\"/>\n"
        "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"{2}\" NodesPerElement=\"1\">\n"
        "          <DataItem ItemType=\"HyperSlab\" Type=\"HyperSlab\" Dimensions=\"{2}\">\n"
        "            <DataItem Dimensions=\"3 1\" NumberType=\"Int\" Format=\"XML\">0 1 {2}</DataItem>\n"
        "            <DataItem Dimensions=\"{3}\" NumberType=\"Int\" Precision=\"8\" "
        "Format=\"HDF\">{4}:{5}/vertex_index</DataItem>\n"
        "          </DataItem>\n"
        "        </Topology>\n"
        "        <Geometry GeometryType=\"XYZ\">\n"
        "          {6}\n"
        "        </Geometry>\n"
        "        <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        "          {7}\n"
        "        </Attribute>\n"
        "        <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
        "          {8}\n"
        "        </Attribute>\n"
        "        <Attribute Name=\"force_magnitude\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        "          {9}\n"
        "        </Attribute>\n"
        "        <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        "          {10}\n"
        "        </Attribute>\n"
        "      </Grid>\n",
        entry.group_name, entry.time_s, n, vertex_index_count_, h5_name, vertex_index_group,
        data_item(vector_dims, "Float", "position"), data_item(scalar_dims, "Float", "radius"),
        data_item(vector_dims, "Float", "velocity"), data_item(scalar_dims, "Float", "force_magnitude"),
        data_item(scalar_dims, "Int", "id"));
  }
  fmt::format_to(out, "    </Grid>\n  </Domain>\n</Xdmf>\n");

  // Atomic, so a reader (or a crash) never sees half a file.
  write_file_atomically(xdmf_path_, std::string_view(xml.data(), xml.size()));
}

}  // namespace dem::io
