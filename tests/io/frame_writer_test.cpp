// FrameWriter: the run folder's frames and series, and their continuation after a restart.
#include "granflow/io/frame_writer.hpp"

#include "test_support.hpp"

namespace granflow {
namespace {

using test::ScratchDir;

ParticleFrame frame_at(double t) {
  ParticleFrame f;
  f.time = t;
  f.positions = {{t, 0, 0}};
  f.extents = {0.01};
  return f;
}

WallFrame walls() {
  WallFrame w;
  w.points = {{0, 0, 0}, {1, 0, 0}};
  w.cells = {{0, 1}};
  return w;
}

TEST(FrameWriter, NamesFramesWithSixDigits) {
  EXPECT_EQ(frame_file_name("particles", 42), "particles_000042.vtp");
  EXPECT_EQ(frame_file_name("walls", 1234567), "walls_1234567.vtp");
}

TEST(FrameWriter, WritesFramesAndTheSeries) {
  ScratchDir dir;
  FrameWriter writer(dir.path());
  for (int i = 0; i < 3; ++i) writer.write(frame_at(0.1 * i), walls());
  EXPECT_EQ(writer.frames_written(), 3);
  for (int i = 0; i < 3; ++i) {
    EXPECT_TRUE(std::filesystem::exists(dir / "frames" / frame_file_name("particles", i)));
    EXPECT_TRUE(std::filesystem::exists(dir / "frames" / frame_file_name("walls", i)));
  }
  const auto series = PvdSeries::load(dir / "particles.pvd");
  ASSERT_EQ(series.entries().size(), 6u);
  EXPECT_EQ(series.entries()[4].file, "frames/particles_000002.vtp");
  EXPECT_EQ(series.entries()[4].part, 0);
  EXPECT_EQ(series.entries()[5].file, "frames/walls_000002.vtp");
  EXPECT_EQ(series.entries()[5].part, 1);
  EXPECT_EQ(series.entries()[5].time, 0.1 * 2);
}

TEST(FrameWriter, ResumeKeepsEarlierFramesAndRenumbersTheRest) {
  // Frames at 0, 0.1, 0.2, 0.3 written; the checkpoint was at 0.1; the restart rewrites 2 and 3.
  ScratchDir dir;
  {
    FrameWriter writer(dir.path());
    for (int i = 0; i < 4; ++i) writer.write(frame_at(0.1 * i), walls());
  }
  FrameWriter resumed = FrameWriter::resume(dir.path(), 0.1);
  EXPECT_EQ(resumed.frames_written(), 2);
  EXPECT_EQ(resumed.series().entries().size(), 4u);
  resumed.write(frame_at(0.2), walls());
  const auto series = PvdSeries::load(dir / "particles.pvd");
  ASSERT_EQ(series.entries().size(), 6u);
  EXPECT_EQ(series.entries()[4].file, "frames/particles_000002.vtp");
  EXPECT_EQ(series.entries()[4].time, 0.2);
}

TEST(FrameWriter, ResumeWithoutASeriesStartsAtZero) {
  ScratchDir dir;
  EXPECT_EQ(FrameWriter::resume(dir.path(), 1.0).frames_written(), 0);
}

}  // namespace
}  // namespace granflow
