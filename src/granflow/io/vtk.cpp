#include "granflow/io/vtk.hpp"

#include <fmt/format.h>

#include <bit>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <optional>
#include <ostream>
#include <sstream>

#include "granflow/core/error.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/io/base64.hpp"

namespace granflow {
namespace {

static_assert(std::endian::native == std::endian::little,
              "VTK output declares byte_order=LittleEndian and writes memory as is");

std::string xml_escape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// VTK "binary" inline data (header_type UInt64, uncompressed): base64 of the byte count as a
// little-endian UInt64 followed by the raw bytes, encoded as one block. `fill(b)` writes the
// bytes into b in parts (Base64Writer), so that neither they nor their text are held whole.
template <class Fill>
void write_block(std::ostream& out, std::size_t bytes, Fill&& fill) {
  Base64Writer b(out);
  const std::uint64_t count = bytes;
  b.write(&count, sizeof count);
  fill(b);
  b.finish();
}

struct ArrayHeader {
  const char* type;  // "Float64", "Int64"
  std::string name;
  int components = 0;  // 0: attribute omitted (connectivity, offsets)
  std::string extra;   // further attributes, e.g. ComponentName0="xx"
};

template <class Fill>
void write_array(std::ostream& out, const std::string& indent, const ArrayHeader& h,
                 std::size_t bytes, Fill&& fill) {
  out << fmt::format("{}<DataArray type=\"{}\" Name=\"{}\"", indent, h.type, xml_escape(h.name));
  if (h.components > 0) out << fmt::format(" NumberOfComponents=\"{}\"", h.components);
  out << h.extra << " format=\"binary\">\n" << indent << "  ";
  write_block(out, bytes, fill);
  out << '\n' << indent << "</DataArray>\n";
}

void write_array(std::ostream& out, const std::string& indent, const ArrayHeader& h,
                 const void* data, std::size_t bytes) {
  write_array(out, indent, h, bytes, [&](Base64Writer& b) { b.write(data, bytes); });
}

void write_doubles(std::ostream& out, const std::string& indent, const std::string& name,
                   int components, const double* v, std::size_t count, std::string extra = {}) {
  write_array(out, indent, {"Float64", name, components, std::move(extra)}, v,
              count * sizeof(double));
}

void write_int64s(std::ostream& out, const std::string& indent, const std::string& name,
                  const std::vector<std::int64_t>& v) {
  write_array(out, indent, {"Int64", name, 0, {}}, v.data(), v.size() * sizeof(std::int64_t));
}

/// The Int64 array first, first + 1, …, first + n − 1, made a chunk at a time.
void write_int64_range(std::ostream& out, const std::string& indent, const std::string& name,
                       std::int64_t first, std::size_t n) {
  write_array(out, indent, {"Int64", name, 0, {}}, n * sizeof(std::int64_t), [&](Base64Writer& b) {
    constexpr std::size_t kChunk = 4096;
    std::int64_t chunk[kChunk];
    for (std::size_t at = 0; at < n; at += kChunk) {
      const std::size_t m = std::min(kChunk, n - at);
      for (std::size_t k = 0; k < m; ++k) chunk[k] = first + static_cast<std::int64_t>(at + k);
      b.write(chunk, m * sizeof(std::int64_t));
    }
  });
}

void write_points(std::ostream& out, const std::vector<std::array<double, 3>>& points) {
  static_assert(sizeof(std::array<double, 3>) == 3 * sizeof(double));
  out << "      <Points>\n";
  write_doubles(out, "        ", "Points", 3, points.empty() ? nullptr : points.front().data(),
                3 * points.size());
  out << "      </Points>\n";
}

void write_file_start(std::ostream& out) {
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n"
         "  <PolyData>\n";
}

void write_file_end(std::ostream& out) {
  out << "    </Piece>\n"
         "  </PolyData>\n"
         "</VTKFile>\n";
}

// Component names ParaView shows for a symmetric tensor in frame.hpp's order.
std::string tensor_component_names() {
  static constexpr const char* kNames[6] = {"XX", "YY", "ZZ", "XY", "YZ", "XZ"};
  std::string s;
  for (int c = 0; c < 6; ++c) s += fmt::format(" ComponentName{}=\"{}\"", c, kNames[c]);
  return s;
}

void check_particle_frame(const ParticleFrame& frame) {
  const std::size_t n = frame.size();
  if (!frame.extents.empty() && frame.extents.size() != n)
    throw RunError(
        fmt::format("particle frame has {} extents for {} particles", frame.extents.size(), n));
  for (const auto& f : frame.fields) {
    if (f.components < 1)
      throw RunError(fmt::format("particle field '{}' has {} components (at least 1 allowed)",
                                 f.name, f.components));
    if (f.values.size() != n * static_cast<std::size_t>(f.components))
      throw RunError(fmt::format(
          "particle field '{}' has {} values; {} particles × {} components need {}", f.name,
          f.values.size(), n, f.components, n * static_cast<std::size_t>(f.components)));
  }
}

/// The field of this name among `fields`, if any.
const Field* field_named(const std::vector<Field>& fields, const std::string& name) {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

/// The PointData attributes a particle frame declares (ParaView's default vectors and tensors):
/// " Vectors=\"velocity\"" and " Tensors=\"stress\"" where the frame has them, as a .vtp and
/// its .pvtp both need.
std::string point_data_attributes(const std::vector<Field>& fields) {
  const Field* velocity = field_named(fields, "velocity");
  const Field* stress = field_named(fields, "stress");
  std::string s;
  if (velocity != nullptr && velocity->components == 3) s += " Vectors=\"velocity\"";
  if (stress != nullptr && stress->components == 6) s += " Tensors=\"stress\"";
  return s;
}

/// Whether the frame's half-extents are written as the array "extent" (ParaView's Glyph filter
/// scales by it): where it has them and no field of that name, and in an empty frame, so that
/// every piece of a .pvtp holds the arrays it declares.
bool writes_extent(bool extents, std::size_t size, const std::vector<Field>& fields) {
  return (extents || size == 0) && field_named(fields, "extent") == nullptr;
}
bool writes_extent(const ParticleFrame& frame) {
  return writes_extent(!frame.extents.empty(), frame.size(), frame.fields);
}

/// A Float64 array of `count` values (`components` per particle) made by frame.parts.
void write_parts(std::ostream& out, const StreamedFrame& frame, const std::string& array,
                 const std::string& name, int components, std::size_t count,
                 std::string extra = {}) {
  write_array(out, "        ", {"Float64", name, components, std::move(extra)},
              count * sizeof(double), [&](Base64Writer& b) {
                frame.parts(
                    array, [&](const double* v, std::size_t n) { b.write(v, n * sizeof(double)); });
              });
}

}  // namespace

void write_vtp_particles(std::ostream& out, const StreamedFrame& frame) {
  const std::size_t n = frame.size;
  write_file_start(out);

  // The simulated time travels with the file, so a lone .vtp still says when it was taken.
  out << "    <FieldData>\n";
  write_array(out, "      ", {"Float64", "TimeValue", 0, " NumberOfTuples=\"1\""}, &frame.time,
              sizeof(double));
  out << "    </FieldData>\n";

  out << fmt::format(
      "    <Piece NumberOfPoints=\"{0}\" NumberOfVerts=\"{0}\" NumberOfLines=\"0\" "
      "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
      n);

  out << "      <PointData" + point_data_attributes(frame.layout) + ">\n";
  for (const auto& f : frame.layout) {
    const bool tensor = f.components == 6;
    write_parts(out, frame, f.name, f.name, f.components,
                n * static_cast<std::size_t>(f.components),
                tensor ? tensor_component_names() : std::string{});
  }
  // The half-extent under one name for both methods.
  if (writes_extent(frame.extents, n, frame.layout))
    write_parts(out, frame, "extent", "extent", 1, frame.extents ? n : 0);
  out << "      </PointData>\n";

  out << "      <Points>\n";
  write_parts(out, frame, "Points", "Points", 3, 3 * n);
  out << "      </Points>\n";

  // One vertex cell per particle: connectivity 0 … n − 1, offsets 1 … n.
  out << "      <Verts>\n";
  write_int64_range(out, "        ", "connectivity", 0, n);
  write_int64_range(out, "        ", "offsets", 1, n);
  out << "      </Verts>\n";

  write_file_end(out);
}

StreamedFrame streamed_layout(const ParticleFrame& frame) {
  StreamedFrame s;
  s.time = frame.time;
  s.size = frame.size();
  s.extents = !frame.extents.empty();
  for (const auto& f : frame.fields) s.layout.push_back({f.name, f.components, {}});
  return s;
}

FrameArray frame_array(const ParticleFrame& frame, const std::string& array) {
  static_assert(sizeof(std::array<double, 3>) == 3 * sizeof(double));
  if (array == "Points")
    return {frame.positions.empty() ? nullptr : frame.positions.front().data(), 3};
  if (array == "extent") return {frame.extents.data(), 1};
  const Field* f = frame.find(array);
  return {f->values.data(), static_cast<std::size_t>(f->components)};
}

void write_vtp_particles(std::ostream& out, const ParticleFrame& frame) {
  check_particle_frame(frame);
  StreamedFrame s = streamed_layout(frame);
  s.parts = [&](const std::string& array,
                const std::function<void(const double*, std::size_t)>& put) {
    const FrameArray a = frame_array(frame, array);
    put(a.values, a.width * frame.size());
  };
  write_vtp_particles(out, s);
}

std::string vtp_particles(const ParticleFrame& frame) {
  std::ostringstream out;
  write_vtp_particles(out, frame);
  return std::move(out).str();
}

std::string pvtp_particles(const ParticleFrame& layout, const std::vector<std::string>& sources) {
  check_particle_frame(layout);
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"PPolyData\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <PPolyData GhostLevel=\"0\">\n";
  // The arrays as vtp_particles writes them, in its order.
  out += "    <PPointData" + point_data_attributes(layout.fields) + ">\n";
  const auto array = [&out](const std::string& name, int components, const std::string& extra) {
    out += fmt::format(
        "      <PDataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\"{}/>\n",
        xml_escape(name), components, extra);
  };
  for (const auto& f : layout.fields)
    array(f.name, f.components, f.components == 6 ? tensor_component_names() : std::string{});
  if (writes_extent(layout)) array("extent", 1, {});
  out += "    </PPointData>\n    <PPoints>\n";
  out += "      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n";
  out += "    </PPoints>\n";
  for (const auto& s : sources) out += fmt::format("    <Piece Source=\"{}\"/>\n", xml_escape(s));
  out += "  </PPolyData>\n</VTKFile>\n";
  return out;
}

std::string vtp_walls(const WallFrame& walls) {
  const std::size_t np = walls.points.size();
  std::vector<std::int64_t> connectivity, offsets;
  offsets.reserve(walls.cells.size());
  for (std::size_t c = 0; c < walls.cells.size(); ++c) {
    const auto& cell = walls.cells[c];
    const std::size_t minimum = walls.polygons ? 3 : 2;
    if (cell.size() < minimum)
      throw RunError(fmt::format("wall cell {} has {} points; a {} needs at least {}", c,
                                 cell.size(), walls.polygons ? "polygon" : "polyline", minimum));
    for (const int i : cell) {
      if (i < 0 || static_cast<std::size_t>(i) >= np)
        throw RunError(
            fmt::format("wall cell {} refers to point {}; there are {} points", c, i, np));
      connectivity.push_back(i);
    }
    offsets.push_back(static_cast<std::int64_t>(connectivity.size()));
  }
  const std::size_t nc = walls.cells.size();

  std::ostringstream out;
  write_file_start(out);
  out << fmt::format(
      "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" "
      "NumberOfStrips=\"0\" NumberOfPolys=\"{}\">\n",
      np, walls.polygons ? 0 : nc, walls.polygons ? nc : 0);

  // Each wall cell's index, so walls can be coloured or extracted one by one.
  std::vector<double> index(nc);
  for (std::size_t c = 0; c < nc; ++c) index[c] = static_cast<double>(c);
  out << "      <CellData>\n";
  write_doubles(out, "        ", "wall", 1, index.data(), index.size());
  out << "      </CellData>\n";

  write_points(out, walls.points);
  const char* section = walls.polygons ? "Polys" : "Lines";
  out << fmt::format("      <{}>\n", section);
  write_int64s(out, "        ", "connectivity", connectivity);
  write_int64s(out, "        ", "offsets", offsets);
  out << fmt::format("      </{}>\n", section);

  write_file_end(out);
  return std::move(out).str();
}

namespace {

std::string xml_unescape(std::string_view s) {
  static constexpr std::pair<std::string_view, char> kEntities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    bool replaced = false;
    if (s[i] == '&') {
      for (const auto& [entity, c] : kEntities) {
        if (s.substr(i, entity.size()) == entity) {
          out += c;
          i += entity.size();
          replaced = true;
          break;
        }
      }
    }
    if (!replaced) out += s[i++];
  }
  return out;
}

// The value of attribute `key` in the text of one element's start tag.
std::optional<std::string> attribute(std::string_view tag, std::string_view key) {
  for (std::size_t at = tag.find(key); at != std::string_view::npos; at = tag.find(key, at + 1)) {
    const bool starts = at > 0 && std::isspace(static_cast<unsigned char>(tag[at - 1]));
    const std::size_t eq = at + key.size();
    if (!starts || eq + 1 >= tag.size() || tag[eq] != '=' || tag[eq + 1] != '"') continue;
    const std::size_t end = tag.find('"', eq + 2);
    if (end == std::string_view::npos) return std::nullopt;
    return xml_unescape(tag.substr(eq + 2, end - eq - 2));
  }
  return std::nullopt;
}

}  // namespace

PvdSeries PvdSeries::load(const std::filesystem::path& path) {
  PvdSeries series(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) return series;
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string text = std::move(buf).str();
  if (text.find("type=\"Collection\"") == std::string::npos)
    throw RunError("cannot continue " + path.string() + ": it is not a ParaView collection");
  for (std::size_t at = text.find("<DataSet"); at != std::string::npos;
       at = text.find("<DataSet", at + 1)) {
    const std::size_t end = text.find('>', at);
    if (end == std::string::npos) break;
    const std::string_view tag = std::string_view(text).substr(at, end - at);
    const auto time = attribute(tag, "timestep");
    const auto file = attribute(tag, "file");
    const auto part = attribute(tag, "part");
    if (!time || !file)
      throw RunError("cannot continue " + path.string() + ": a DataSet lacks timestep or file");
    try {
      series.add(std::stod(*time), *file, part ? std::stoi(*part) : 0);
    } catch (const std::logic_error&) {
      throw RunError("cannot continue " + path.string() + ": bad DataSet timestep '" + *time +
                     "' or part");
    }
  }
  return series;
}

void PvdSeries::drop_after(double time) {
  std::erase_if(entries_, [time](const Entry& e) { return e.time > time; });
}

void PvdSeries::add(double time, const std::string& file, int part) {
  entries_.push_back({time, file, part});
}

void PvdSeries::write() const {
  std::string out =
      "<?xml version=\"1.0\"?>\n"
      "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" "
      "header_type=\"UInt64\">\n"
      "  <Collection>\n";
  for (const auto& e : entries_) {
    // Shortest text that reads back to the same double: ParaView sorts and matches on it.
    out += fmt::format("    <DataSet timestep=\"{}\" group=\"\" part=\"{}\" file=\"{}\"/>\n",
                       e.time, e.part, xml_escape(e.file));
  }
  out +=
      "  </Collection>\n"
      "</VTKFile>\n";
  write_file_atomic(path_, out);
}

}  // namespace granflow
