// scripts/report.py on synthetic run, drum, comparison and sweep folders written with the same
// writers the run driver uses (io/vtk, analysis measures, study tables): every expected file
// appears and every figure is a non-trivial PNG.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "granflow/analysis/measures.hpp"
#include "granflow/io/atomic_file.hpp"
#include "granflow/io/base64.hpp"
#include "granflow/io/vtk.hpp"
#include "granflow/study/sweep_table.hpp"

namespace granflow {
namespace {

namespace fs = std::filesystem;

/// A particle frame: lattice points under `height(x)` (column) or inside the drum under a line.
template <class Inside, class Velocity>
ParticleFrame lattice(double t, double d, double x0, double x1, double y0, double y1, Inside inside,
                      Velocity velocity) {
  ParticleFrame f;
  f.time = t;
  Field v{"velocity", 3, {}};
  Field id{"id", 1, {}};
  int k = 0;
  for (double x = x0 + d / 2; x < x1; x += d)
    for (double y = y0 + d / 2; y < y1; y += d) {
      const double r = (k++ % 3 == 0) ? 0.4 * d : 0.5 * d;  // bidisperse look
      if (!inside(x, y, r)) continue;
      f.positions.push_back({x, y, 0.0});
      f.extents.push_back(r);
      const auto [vx, vy] = velocity(x, y);
      v.values.insert(v.values.end(), {vx, vy, 0.0});
      id.values.push_back(static_cast<double>(f.size()));
    }
  f.fields = {v, id};
  return f;
}

struct RunSpec {
  std::string method = "dem";
  std::string case_type = "column_collapse";
  double spread = 1.0;  // how far the synthetic collapse goes (changes the final shape)
};

/// Writes a run folder as the driver does (summary.json, measures.csv, surface.csv, frames,
/// particles.pvd, case.toml, and the measures' extra files).
void write_run(const fs::path& dir, const RunSpec& spec) {
  fs::create_directories(dir / "frames");
  const bool drum = spec.case_type == "drum";
  const double d = spec.method == "sph" ? 0.005 : 0.004;  // ~1500 / 900 particles: a fast test
  std::unique_ptr<CaseMeasures> measures;
  if (drum) {
    DrumMeasureSettings s;
    s.angular_velocity = 2 * std::numbers::pi;
    measures = make_drum_measures(s);
  } else {
    measures = make_column_measures(ColumnMeasureSettings{});
  }
  PvdSeries pvd(dir / "particles.pvd");
  std::string mcsv, scsv = "time,x,y\n";
  const std::vector<double> times =
      drum ? std::vector<double>{0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 3.5}
           : std::vector<double>{0, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0};
  int frame_no = 0;
  for (double t : times) {
    ParticleFrame f;
    WallFrame w;
    if (drum) {
      const double R = 0.125, ang = 35.0 * (1 - std::exp(-t / 0.5)) * std::numbers::pi / 180;
      const double wobble = 0.003 * std::sin(9 * t);
      f = lattice(
          t, d, -R, R, -R, R,
          [&](double x, double y, double r) {
            return std::hypot(x, y) <= R - r && y + r <= std::tan(ang) * x - 0.06 + wobble;
          },
          [&](double x, double y) {
            return std::pair{-2 * std::numbers::pi * y * 0.3, 2 * std::numbers::pi * x * 0.3};
          });
      for (int i = 0; i <= 64; ++i) {
        const double a = 2 * std::numbers::pi * i / 64;
        w.points.push_back({R * std::cos(a), R * std::sin(a), 0.0});
      }
      std::vector<int> ring(65);
      for (int i = 0; i <= 64; ++i) ring[i] = i % 65;
      w.cells.push_back(ring);
    } else {
      const double s = std::min(1.0, t / 0.5) * spec.spread;
      auto height = [&](double x) {
        const double rect = x <= 0.2 ? 0.1 : 0.0;
        const double toe = 0.2 + 0.22 * spec.spread;
        const double fin = x <= 0.08 ? 0.1 : std::max(0.0, 0.1 * (toe - x) / (toe - 0.08));
        return (1 - s) * rect + s * fin;
      };
      const double rate = t < 0.5 ? 1.0 - t / 0.5 : 0.0;
      f = lattice(
          t, d, 0.0, 0.6, 0.0, 0.11,
          [&](double x, double y, double r) { return y + r <= height(x); },
          [&](double x, double y) {
            return std::pair{rate * 2.0 * x, -rate * y};
          });
      w.points = {{0, 0.3, 0}, {0, 0, 0}, {0.6, 0, 0}, {0.6, 0.3, 0}};
      w.cells = {{0, 1, 2, 3}};
    }
    const FrameMeasures m = measures->at_frame(f);
    if (mcsv.empty()) {
      mcsv = "time";
      for (const auto& q : m.values) mcsv += "," + q.name;
      mcsv += "\n";
    }
    mcsv += fmt::format("{}", t);
    for (const auto& q : m.values) mcsv += fmt::format(",{}", q.value);
    mcsv += "\n";
    for (std::size_t i = 0; i < m.surface.x.size(); ++i)
      scsv += fmt::format("{},{},{}\n", t, m.surface.x[i], m.surface.y[i]);
    const std::string pname = fmt::format("frames/particles_{:06d}.vtp", frame_no);
    const std::string wname = fmt::format("frames/walls_{:06d}.vtp", frame_no);
    write_file_atomic(dir / pname, vtp_particles(f));
    write_file_atomic(dir / wname, vtp_walls(w));
    pvd.add(t, pname, 0);
    ++frame_no;
  }
  pvd.write();
  write_file_atomic(dir / "measures.csv", mcsv);
  write_file_atomic(dir / "surface.csv", scsv);
  for (const auto& extra : measures->files()) write_file_atomic(dir / extra.name, extra.contents);
  nlohmann::json j;
  j["method"] = spec.method;
  j["case"] = spec.case_type;
  j["dimension"] = 2;
  j["particles"] = 2000;
  j["steps"] = 10000;
  j["time_step_s"] = 1e-4;
  j["end_time_s"] = times.back();
  j["wall_seconds"] = 12.5;
  j["threads"] = 2;
  for (const auto& q : measures->summary()) j["measures"][q.name] = q.value;
  write_file_atomic(dir / "summary.json", j.dump(2));
  write_file_atomic(dir / "case.toml", fmt::format("[case]\ntype = \"{}\"\nmethod = \"{}\"\n",
                                                   spec.case_type, spec.method));
}

class Report : public ::testing::Test {
 protected:
  fs::path root_ = fs::temp_directory_path() / ("granflow_report_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(root_); }
  // GRANFLOW_KEEP_REPORT=1 keeps the folders to look at the figures.
  void TearDown() override {
    if (!HasFailure() && std::getenv("GRANFLOW_KEEP_REPORT") == nullptr) fs::remove_all(root_);
  }

  /// Runs report.py on dir (the paper's numbers from this build's granflow); its exit status.
  static int report(const fs::path& dir) {
    const std::string cmd = fmt::format(
        "/usr/bin/python3 '{}/scripts/report.py' '{}' --granflow '{}' > '{}' 2>&1",
        GRANFLOW_SOURCE_DIR, dir.string(), GRANFLOW_BINARY, (dir / "report.log").string());
    return std::system(cmd.c_str());
  }

  /// A PNG that holds a real picture: the signature, and more than a near-blank image's bytes.
  static void expect_png(const fs::path& p) {
    ASSERT_TRUE(fs::exists(p)) << p;
    std::ifstream in(p, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    EXPECT_EQ(std::string(sig + 1, 3), "PNG") << p;
    EXPECT_GT(fs::file_size(p), 20000u) << p;  // a blank 800×600 PNG is a few kB
  }

  static std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

TEST_F(Report, ColumnRun) {
  write_run(root_ / "run", {});
  ASSERT_EQ(report(root_ / "run"), 0) << slurp(root_ / "run" / "report.log");
  const fs::path out = root_ / "run" / "report";
  for (const char* png : {"surfaces.png", "snapshots.png", "measures.png"}) expect_png(out / png);
  const std::string md = slurp(out / "report.md");
  EXPECT_NE(md.find("runout_m"), std::string::npos);
  EXPECT_NE(md.find("0.42"), std::string::npos);  // the experiment's run-out is shown
  EXPECT_NE(slurp(out / "index.html").find("<img src='surfaces.png'"), std::string::npos);
}

TEST_F(Report, DrumRun) {
  write_run(root_ / "drum", {"sph", "drum", 1.0});
  ASSERT_TRUE(fs::exists(root_ / "drum" / "drum_surface_mean.csv"));
  ASSERT_EQ(report(root_ / "drum"), 0) << slurp(root_ / "drum" / "report.log");
  const fs::path out = root_ / "drum" / "report";
  for (const char* png : {"surfaces.png", "snapshots.png", "measures.png", "velocity_grid.png"})
    expect_png(out / png);
  EXPECT_NE(slurp(out / "report.md").find("dynamic_angle_deg"), std::string::npos);
}

TEST_F(Report, Comparison) {
  write_run(root_ / "cmp" / "dem", {"dem", "column_collapse", 1.0});
  write_run(root_ / "cmp" / "sph", {"sph", "column_collapse", 0.8});
  ASSERT_EQ(report(root_ / "cmp"), 0) << slurp(root_ / "cmp" / "report.log");
  for (const char* png : {"surfaces.png", "surfaces_final.png", "snapshots.png"})
    expect_png(root_ / "cmp" / "report" / png);
  expect_png(root_ / "cmp" / "report" / "runs" / "sph" / "surfaces.png");
}

TEST_F(Report, Sweep) {
  const fs::path sw = root_ / "sweep";
  std::vector<SweepRow> rows;
  for (double psi : {0.0, 5.0}) {
    const std::string name = fmt::format("material.dilatancy_angle={}", psi);
    write_run(sw / name, {"sph", "column_collapse", 0.8 + psi / 25});
    const RunSummary s = read_run_summary(sw / name / "summary.json");
    rows.push_back({name, {{"material.dilatancy_angle", psi}}, s.measures});
  }
  write_sweep_tables(sw, rows, {"column_collapse", "sph"});
  write_file_atomic(sw / "sweep.json", R"({"vary": ["material.dilatancy_angle"]})");
  ASSERT_EQ(report(sw), 0) << slurp(sw / "report.log");
  for (const char* png : {"surfaces.png", "surfaces_final.png", "measures.png"})
    expect_png(sw / "report" / png);
  const std::string md = slurp(sw / "report" / "report.md");
  EXPECT_NE(md.find("| 0.02146 |"), std::string::npos) << md;  // the paper's ψ = 5° area, m²
}

}  // namespace
}  // namespace granflow

namespace granflow {
namespace {

// report.py's VTK reader on the other encodings ParaView and other writers produce: ascii data,
// binary data with a UInt32 header (VTK's default), and zlib-compressed binary blocks.
TEST(ReportVtp, ReadsAsciiUInt32AndCompressedArrays) {
  const fs::path dir = fs::temp_directory_path() / ("granflow_vtp_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string head =
      "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" "
      "byte_order=\"LittleEndian\" header_type=\"UInt32\"{}>\n<PolyData>\n"
      "<Piece NumberOfPoints=\"2\" NumberOfVerts=\"0\">\n<PointData>\n{}</PointData>\n"
      "<Points>\n{}</Points>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  // ascii
  write_file_atomic(
      dir / "ascii.vtp",
      fmt::format(fmt::runtime(head), "",
                  "<DataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\" "
                  "format=\"ascii\">1 2 0 3 4 0</DataArray>\n",
                  "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0.1 0.2 "
                  "0 0.3 0.4 0</DataArray>\n"));
  // binary, UInt32 header: base64 of (byte count, doubles)
  const double pts[6] = {0.1, 0.2, 0.0, 0.3, 0.4, 0.0};
  const float vel[6] = {1, 2, 0, 3, 4, 0};
  auto block = [](const void* data, std::uint32_t bytes) {
    std::string raw(4 + bytes, '\0');
    std::memcpy(raw.data(), &bytes, 4);
    std::memcpy(raw.data() + 4, data, bytes);
    std::string out;
    append_base64(out, raw);
    return out;
  };
  write_file_atomic(
      dir / "binary32.vtp",
      fmt::format(fmt::runtime(head), "",
                  "<DataArray type=\"Float32\" Name=\"velocity\" NumberOfComponents=\"3\" "
                  "format=\"binary\">" +
                      block(vel, sizeof vel) + "</DataArray>\n",
                  "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">" +
                      block(pts, sizeof pts) + "</DataArray>\n"));
  const std::string cmd = fmt::format(
      "cd '{0}/scripts' && /usr/bin/python3 -c \""
      "import report, zlib, base64, struct\n"
      "for name in ('ascii', 'binary32'):\n"
      "    f = report.read_vtp('{1}/' + name + '.vtp')\n"
      "    assert f['points'].shape == (2, 3), f\n"
      "    assert abs(f['points'][1, 1] - 0.4) < 1e-12, f\n"
      "    assert list(f['fields']['velocity'][1]) == [3, 4, 0], f\n"
      "raw = struct.pack('<6d', 0.1, 0.2, 0, 0.3, 0.4, 0)\n"
      "z = zlib.compress(raw)\n"
      "text = base64.b64encode(struct.pack('<4I', 1, len(raw), len(raw), len(z))).decode()"
      " + base64.b64encode(z).decode()\n"
      "import xml.etree.ElementTree as ET\n"
      "el = ET.fromstring('<DataArray type=\\\"Float64\\\" format=\\\"binary\\\">' + text + "
      "'</DataArray>')\n"
      "v = report.decode_array(el, 'UInt32', True)\n"
      "assert abs(v[4] - 0.4) < 1e-12 and len(v) == 6, v\n"
      "\" > '{1}/log.txt' 2>&1",
      GRANFLOW_SOURCE_DIR, dir.string());
  const int rc = std::system(cmd.c_str());
  std::ifstream log(dir / "log.txt");
  std::stringstream s;
  s << log.rdbuf();
  EXPECT_EQ(rc, 0) << s.str();
  if (rc == 0) fs::remove_all(dir);
}

}  // namespace
}  // namespace granflow
