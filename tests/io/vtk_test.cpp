// VTK output read back by an independent reader (tests/io/read_vtp.py: Python's xml.etree,
// base64 and struct), so the files are checked against the VTK format, not against our writer.
#include "granflow/io/vtk.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <tuple>

#include "granflow/core/error.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/io/base64.hpp"
#include "test_support.hpp"

namespace granflow {
namespace {

using nlohmann::json;
using test::ScratchDir;

// Runs tests/io/`script` on `file`: its exit status and stdout.
std::pair<int, std::string> run_reader(const std::string& script,
                                       const std::filesystem::path& file) {
  const std::string cmd = std::string("/usr/bin/python3 ") + GRANFLOW_SOURCE_DIR + "/tests/io/" +
                          script + " '" + file.string() + "'";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return {-1, "cannot run " + cmd};
  std::string out;
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// The independent reader's JSON view of `file`. Fails the test when the reader refuses it.
json read_back(const std::filesystem::path& file) {
  const auto [status, out] = run_reader("read_vtp.py", file);
  EXPECT_EQ(status, 0) << "reader failed on " << file;
  if (status != 0) return json{};
  return json::parse(out);
}

ParticleFrame sample_frame() {
  ParticleFrame f;
  f.dimension = 3;
  f.time = 0.123456789012345678;
  f.positions = {{0.0, 0.1, 0.0}, {1.5, -2.25, 3.0e-7}, {1e300, -0.0, 4.9e-324}};
  f.extents = {0.001, 0.002, 0.003};
  f.fields.push_back({"velocity", 3, {1, 2, 3, 4, 5, 6, -7, -8, -9.5}});
  f.fields.push_back({"id", 1, {0, 1, 2}});
  std::vector<double> stress(18);
  for (std::size_t i = 0; i < stress.size(); ++i) stress[i] = 0.1 * static_cast<double>(i) - 1;
  f.fields.push_back({"stress", 6, stress});
  f.fields.push_back({"plastic_strain", 1, {0.0, 1.0 / 3.0, 2.0 / 3.0}});
  return f;
}

TEST(Base64, MatchesRfc4648Vectors) {
  // RFC 4648 §10 test vectors.
  const std::pair<const char*, const char*> cases[] = {{"", ""},
                                                       {"f", "Zg=="},
                                                       {"fo", "Zm8="},
                                                       {"foo", "Zm9v"},
                                                       {"foob", "Zm9vYg=="},
                                                       {"fooba", "Zm9vYmE="},
                                                       {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, want] : cases) {
    std::string out;
    append_base64(out, in);
    EXPECT_EQ(out, want) << in;
  }
  std::string out;
  append_base64(out, std::string("\xff\xfe\x00", 3));
  EXPECT_EQ(out, "//4A");
}

// The encoding of a byte stream written in parts is that of the whole, wherever it is cut
// (a group of three bytes straddling parts, the padding at the end only).
TEST(Base64, WriterInPartsMatchesTheWhole) {
  std::string bytes;
  for (int k = 0; k < 40; ++k) bytes += static_cast<char>((k * 73 + 11) & 0xff);
  for (std::size_t n = 0; n <= bytes.size(); ++n) {
    const std::string whole = bytes.substr(0, n);
    std::string want;
    append_base64(want, whole);
    for (std::size_t a = 0; a <= n; ++a) {
      for (std::size_t b = a; b <= n; b += 2) {
        std::ostringstream out;
        Base64Writer w(out);
        w.write(whole.data(), a);
        w.write(whole.data() + a, b - a);
        w.write(whole.data() + b, n - b);
        w.finish();
        EXPECT_EQ(out.str(), want) << n << " cut at " << a << ", " << b;
      }
    }
  }
}

TEST(Vtp, ParticlesReadBackWithEveryField) {
  ScratchDir dir;
  const ParticleFrame frame = sample_frame();
  write_file_atomic(dir / "p.vtp", vtp_particles(frame));
  const json r = read_back(dir / "p.vtp");
  ASSERT_FALSE(r.is_null());

  EXPECT_EQ(r["number_of_points"], 3);
  ASSERT_EQ(r["points"].size(), 9u);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t c = 0; c < 3; ++c)
      EXPECT_EQ(r["points"][3 * i + c].get<double>(), frame.positions[i][c]);  // bit-exact
  EXPECT_EQ(r["field_data"]["TimeValue"][0].get<double>(), frame.time);

  // One vertex cell per point, in order.
  ASSERT_EQ(r["verts"].size(), 3u);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(r["verts"][i], json::array({i}));
  EXPECT_TRUE(r["lines"].empty());
  EXPECT_TRUE(r["polys"].empty());

  const json& pd = r["point_data"];
  for (const Field& f : frame.fields) {
    ASSERT_TRUE(pd.contains(f.name)) << f.name;
    EXPECT_EQ(pd[f.name]["type"], "Float64");
    EXPECT_EQ(pd[f.name]["components"], f.components) << f.name;
    ASSERT_EQ(pd[f.name]["values"].size(), f.values.size()) << f.name;
    for (std::size_t k = 0; k < f.values.size(); ++k)
      EXPECT_EQ(pd[f.name]["values"][k].get<double>(), f.values[k]) << f.name << "[" << k << "]";
  }
  ASSERT_TRUE(pd.contains("extent"));
  EXPECT_EQ(pd["extent"]["values"][2].get<double>(), 0.003);
  EXPECT_EQ(pd.size(), frame.fields.size() + 1);
  EXPECT_EQ(r["point_data_attributes"]["Vectors"], "velocity");
  EXPECT_EQ(r["point_data_attributes"]["Tensors"], "stress");
}

TEST(Vtp, VtkItselfReadsParticlesAndWalls) {
  // VTK's own reader, where Debian's python3-vtk9 is installed (not required by the build).
  ScratchDir dir;
  const ParticleFrame frame = sample_frame();
  write_file_atomic(dir / "p.vtp", vtp_particles(frame));
  auto [status, out] = run_reader("read_with_vtk.py", dir / "p.vtp");
  if (status == 77) GTEST_SKIP() << "VTK's Python module (python3-vtk9) is not installed";
  ASSERT_EQ(status, 0) << "VTK refused the particle file";
  json r = json::parse(out);
  EXPECT_EQ(r["number_of_points"], 3);
  EXPECT_EQ(r["verts"], 3);
  EXPECT_EQ(r["points"][3].get<double>(), 1.5);
  for (const Field& f : frame.fields) {
    EXPECT_EQ(r["point_data"][f.name]["components"], f.components) << f.name;
    for (std::size_t k = 0; k < f.values.size(); ++k)
      EXPECT_EQ(r["point_data"][f.name]["values"][k].get<double>(), f.values[k]) << f.name;
  }
  EXPECT_EQ(r["vectors"], "velocity");
  EXPECT_EQ(r["tensors"], "stress");  // VTK takes the 6-component array as a symmetric tensor
  EXPECT_EQ(r["field_data"]["TimeValue"]["values"][0].get<double>(), frame.time);

  WallFrame w;
  w.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  w.cells = {{0, 1, 2}, {1, 2}};
  write_file_atomic(dir / "w.vtp", vtp_walls(w));
  std::tie(status, out) = run_reader("read_with_vtk.py", dir / "w.vtp");
  ASSERT_EQ(status, 0) << "VTK refused the wall file";
  r = json::parse(out);
  EXPECT_EQ(r["lines"], 2);
  EXPECT_EQ(r["polys"], 0);

  write_file_atomic(dir / "e.vtp", vtp_particles(ParticleFrame{}));
  std::tie(status, out) = run_reader("read_with_vtk.py", dir / "e.vtp");
  ASSERT_EQ(status, 0) << "VTK refused the empty frame";
  EXPECT_EQ(json::parse(out)["number_of_points"], 0);
}

TEST(Vtp, StressCarriesSymmetricTensorComponentNames) {
  const std::string text = vtp_particles(sample_frame());
  EXPECT_NE(text.find("Name=\"stress\" NumberOfComponents=\"6\" ComponentName0=\"XX\""),
            std::string::npos);
  EXPECT_NE(text.find("ComponentName5=\"XZ\""), std::string::npos);
}

// The names and component counts of the DataArrays between `open` and `close` in `text`.
std::vector<std::pair<std::string, std::string>> arrays_in(const std::string& text,
                                                           const std::string& open,
                                                           const std::string& close) {
  const std::size_t a = text.find(open), b = text.find(close);
  EXPECT_NE(a, std::string::npos) << open;
  EXPECT_NE(b, std::string::npos) << close;
  if (a == std::string::npos || b == std::string::npos) return {};
  const std::string part = text.substr(a, b - a);
  const std::regex array("Name=\"([^\"]*)\" NumberOfComponents=\"([0-9]+)\"");
  std::vector<std::pair<std::string, std::string>> out;
  for (auto m = std::sregex_iterator(part.begin(), part.end(), array); m != std::sregex_iterator();
       ++m)
    out.emplace_back((*m)[1], (*m)[2]);
  return out;
}

TEST(Pvtp, DeclaresThePiecesArraysInTheirOrderAndListsThePieces) {
  const ParticleFrame frame = sample_frame();
  const std::string piece = vtp_particles(frame);
  const std::string whole = pvtp_particles(frame, {"f_1/piece_0.vtp", "f_1/piece_1.vtp"});
  const auto declared = arrays_in(whole, "<PPointData", "</PPointData>");
  EXPECT_EQ(declared.size(), 5u);  // velocity, id, stress, plastic_strain, extent
  EXPECT_EQ(declared, arrays_in(piece, "<PointData", "</PointData>"));
  EXPECT_NE(whole.find("<VTKFile type=\"PPolyData\""), std::string::npos);
  EXPECT_NE(whole.find("<PPointData Vectors=\"velocity\" Tensors=\"stress\">"), std::string::npos);
  EXPECT_NE(whole.find("Name=\"Points\" NumberOfComponents=\"3\""), std::string::npos);
  const std::size_t first = whole.find("<Piece Source=\"f_1/piece_0.vtp\"/>");
  ASSERT_NE(first, std::string::npos);
  EXPECT_NE(whole.find("<Piece Source=\"f_1/piece_1.vtp\"/>", first), std::string::npos);
}

TEST(Vtp, EmptyFrameIsAValidFile) {
  ScratchDir dir;
  ParticleFrame frame;
  frame.time = 2.5;
  frame.fields.push_back({"velocity", 3, {}});
  write_file_atomic(dir / "empty.vtp", vtp_particles(frame));
  const json r = read_back(dir / "empty.vtp");
  ASSERT_FALSE(r.is_null());
  EXPECT_EQ(r["number_of_points"], 0);
  EXPECT_TRUE(r["points"].empty());
  EXPECT_TRUE(r["verts"].empty());
  EXPECT_EQ(r["point_data"]["velocity"]["components"], 3);
  EXPECT_EQ(r["point_data"]["extent"]["components"], 1);  // as a piece of a .pvtp needs it
  EXPECT_EQ(r["field_data"]["TimeValue"][0].get<double>(), 2.5);
}

TEST(Vtp, FieldNamesAreXmlEscaped) {
  ScratchDir dir;
  ParticleFrame frame;
  frame.positions = {{0, 0, 0}};
  frame.fields.push_back({"a<b & \"c\"", 1, {7.0}});
  write_file_atomic(dir / "esc.vtp", vtp_particles(frame));
  const json r = read_back(dir / "esc.vtp");
  ASSERT_FALSE(r.is_null());
  EXPECT_EQ(r["point_data"]["a<b & \"c\""]["values"][0].get<double>(), 7.0);
}

TEST(Vtp, FieldOfWrongSizeIsRefused) {
  ParticleFrame frame;
  frame.positions = {{0, 0, 0}, {1, 0, 0}};
  frame.fields.push_back({"velocity", 3, {1, 2, 3}});
  try {
    vtp_particles(frame);
    FAIL() << "no exception";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("'velocity' has 3 values"), std::string::npos) << e.what();
  }
}

TEST(Vtp, WallPolylinesIn2D) {
  ScratchDir dir;
  WallFrame w;
  w.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 0, 0}, {2, 1, 0}};
  w.cells = {{0, 1, 2}, {3, 4}};
  write_file_atomic(dir / "w.vtp", vtp_walls(w));
  const json r = read_back(dir / "w.vtp");
  ASSERT_FALSE(r.is_null());
  EXPECT_EQ(r["number_of_points"], 5);
  EXPECT_EQ(r["lines"], json::parse("[[0,1,2],[3,4]]"));
  EXPECT_TRUE(r["polys"].empty());
  EXPECT_EQ(r["points"][7].get<double>(), 1.0);  // point 2, y
  EXPECT_EQ(r["cell_data"]["wall"]["values"], json::parse("[0.0, 1.0]"));
}

TEST(Vtp, WallPolygonsIn3D) {
  ScratchDir dir;
  WallFrame w;
  w.polygons = true;
  w.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}};
  w.cells = {{0, 1, 2, 3}, {0, 1, 4}};
  write_file_atomic(dir / "w3.vtp", vtp_walls(w));
  const json r = read_back(dir / "w3.vtp");
  ASSERT_FALSE(r.is_null());
  EXPECT_EQ(r["polys"], json::parse("[[0,1,2,3],[0,1,4]]"));
  EXPECT_TRUE(r["lines"].empty());
}

TEST(Vtp, EmptyWallsAreAValidFile) {
  ScratchDir dir;
  write_file_atomic(dir / "none.vtp", vtp_walls(WallFrame{}));
  const json r = read_back(dir / "none.vtp");
  ASSERT_FALSE(r.is_null());
  EXPECT_EQ(r["number_of_points"], 0);
  EXPECT_TRUE(r["lines"].empty());
}

TEST(Vtp, WallCellWithABadIndexIsRefused) {
  WallFrame w;
  w.points = {{0, 0, 0}, {1, 0, 0}};
  w.cells = {{0, 2}};
  EXPECT_THROW(vtp_walls(w), RunError);
}

TEST(Pvd, ListsEveryDatasetWithTimeAndPart) {
  ScratchDir dir;
  PvdSeries series(dir / "particles.pvd");
  series.add(0.0, "frames/particles_000000.vtp");
  series.add(0.0, "frames/walls_000000.vtp", 1);
  series.add(0.1, "frames/particles_000001.vtp");
  series.add(0.30000000000000004, "frames/walls_000001.vtp", 1);
  series.write();
  const json r = read_back(dir / "particles.pvd");
  ASSERT_FALSE(r.is_null());
  const json want = json::parse(R"([
    {"timestep": 0.0, "part": 0, "file": "frames/particles_000000.vtp"},
    {"timestep": 0.0, "part": 1, "file": "frames/walls_000000.vtp"},
    {"timestep": 0.1, "part": 0, "file": "frames/particles_000001.vtp"},
    {"timestep": 0.30000000000000004, "part": 1, "file": "frames/walls_000001.vtp"}])");
  EXPECT_EQ(r["datasets"], want);  // times round-trip exactly
}

TEST(Pvd, EmptySeriesIsWellFormed) {
  ScratchDir dir;
  PvdSeries(dir / "e.pvd").write();
  const json r = read_back(dir / "e.pvd");
  ASSERT_FALSE(r.is_null());
  EXPECT_TRUE(r["datasets"].empty());
}

TEST(Pvd, LoadContinuesASeriesAndDropsLaterEntries) {
  // A restart from a checkpoint at t = 0.2 keeps the frames up to 0.2 and writes the rest anew.
  ScratchDir dir;
  PvdSeries first(dir / "particles.pvd");
  for (int i = 0; i <= 4; ++i) {
    first.add(0.1 * i, "frames/particles_" + std::to_string(i) + ".vtp");
    first.add(0.1 * i, "frames/walls_" + std::to_string(i) + ".vtp", 1);
  }
  first.add(0.5, "odd & \"quoted\".vtp");
  first.write();

  PvdSeries again = PvdSeries::load(dir / "particles.pvd");
  ASSERT_EQ(again.entries().size(), first.entries().size());
  for (std::size_t k = 0; k < again.entries().size(); ++k) {
    EXPECT_EQ(again.entries()[k].time, first.entries()[k].time);  // exact round trip
    EXPECT_EQ(again.entries()[k].file, first.entries()[k].file);
    EXPECT_EQ(again.entries()[k].part, first.entries()[k].part);
  }
  again.drop_after(0.1 * 2);
  ASSERT_EQ(again.entries().size(), 6u);
  EXPECT_EQ(again.entries().back().file, "frames/walls_2.vtp");
  again.add(0.3, "frames/particles_3.vtp");
  again.write();
  const json r = read_back(dir / "particles.pvd");
  ASSERT_FALSE(r.is_null());
  ASSERT_EQ(r["datasets"].size(), 7u);
  EXPECT_EQ(r["datasets"][6]["file"], "frames/particles_3.vtp");
}

TEST(Pvd, LoadOfAMissingFileIsEmptyAndOfAnotherFileIsRefused) {
  ScratchDir dir;
  EXPECT_TRUE(PvdSeries::load(dir / "absent.pvd").entries().empty());
  write_file_atomic(dir / "bad.pvd", "<VTKFile type=\"PolyData\"></VTKFile>");
  EXPECT_THROW(PvdSeries::load(dir / "bad.pvd"), RunError);
}

}  // namespace
}  // namespace granflow
