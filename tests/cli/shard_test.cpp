// SPEC §12 through the tool: parts of a still merged bit for bit, parts of a sequence, the index from
// a batch system's environment, re-runs that resume, and merges that refuse what does not belong.
#include <filesystem>
#include <fstream>
#include <string>

#include "cli/cli_support.h"

namespace rtwave {
namespace {

// A small path-traced still: the atrium moves (its banners), so parts also pose it.
const std::string kStill = "render atrium --size 40x24 --spp 7 --tonemap agx --time 0.6 ";

TEST_F(Cli, PartsOfAStillMergeIntoTheSingleRenderBitForBit) {
  Result r = run(kStill + "-o " + path("whole.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run(kStill + "-o " + path("whole.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // Uneven parts (2, 2, 3 samples), one of them from Slurm's environment, given to merge out of order.
  for (const char* k : {"0/3", "2/3"}) {
    r = run(kStill + "--shard " + k + " -o " + path("part_%d.exr"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
  }
  r = run(kStill + "-o " + path("part_%d.exr"), "SLURM_ARRAY_TASK_ID=11 SLURM_ARRAY_TASK_MIN=10 SLURM_ARRAY_TASK_COUNT=3 ");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("part 1/3 ($SLURM_ARRAY_TASK_ID and $SLURM_ARRAY_TASK_COUNT"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("samples 2..3 of 7"), std::string::npos) << r.output;
  const std::string parts = path("part_2.exr") + " " + path("part_0.exr") + " " + path("part_1.exr");
  r = run("merge " + parts + " -o " + path("merged.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run("merge " + parts + " -o " + path("merged.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string whole = readAll(path("whole.png"));
  ASSERT_GT(whole.size(), 100u);
  EXPECT_EQ(readAll(path("merged.png")), whole);
  EXPECT_EQ(readAll(path("merged.exr")), readAll(path("whole.exr")));
  // A part is its own samples' image: not the whole one.
  EXPECT_NE(readAll(path("part_0.exr")), readAll(path("part_1.exr")));
  // Nothing but the outputs is left in the folder (parts are written to a temporary name, then renamed).
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir_)) files += e.path().filename().string()[0] == '.' ? 100 : 1;
  EXPECT_EQ(files, 7u);
}

TEST_F(Cli, MergeRefusesPartsThatDoNotMakeOneImage) {
  for (const char* k : {"0", "1"}) {
    const Result r = run(kStill + "--shard " + std::string(k) + "/2 -o " + path(std::string("p") + k + ".exr"));
    ASSERT_EQ(r.exitCode, 0) << r.output;
  }
  Result r = run("render atrium --size 40x24 --spp 7 --tonemap agx --time 0.6 --camera 0,2,9,0,2,0,50 --shard 1/2 -o " +
                 path("other_camera.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run(kStill + "--shard 1/3 -o " + path("third.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run("merge " + path("p0.exr") + " " + path("other_camera.exr") + " -o " + path("m.png"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("other_camera.exr: another job than"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("its camera is"), std::string::npos) << r.output;
  r = run("merge " + path("p0.exr") + " -o " + path("m.png"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("samples 3..6 of the job's 7 are in no part given"), std::string::npos) << r.output;
  r = run("merge " + path("p0.exr") + " " + path("third.exr") + " " + path("p1.exr") + " -o " + path("m.png"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("both hold sample 2:"), std::string::npos) << r.output;
  r = run("merge " + path("p0.exr") + " " + path("missing.exr") + " -o " + path("m.png"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("missing.exr: no such file"), std::string::npos) << r.output;
  r = run(kStill + "-o " + path("plain.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run("merge " + path("plain.exr") + " -o " + path("m.png"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("plain.exr: not a part of an image rendered in parts"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(path("m.png")));
}

TEST_F(Cli, ShardOptionsAreChecked) {
  for (const char* bad : {"3/3", "1/0", "x/2", "-1/2", "1/2/3"}) {
    const Result r = run(kStill + "--shard " + bad + " -o " + path("p.exr"));
    EXPECT_EQ(r.exitCode, 2) << bad << ": " << r.output;
    EXPECT_EQ(ownLines(r.output), 1u) << r.output;
  }
  Result r = run(kStill + "--shard 0/2 -o " + path("p.png"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("only OpenEXR keeps"), std::string::npos) << r.output;
  r = run(kStill + "--shard 4 -o " + path("p.exr"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("neither is set: give --shard K/4"), std::string::npos) << r.output;
  r = run(kStill + "--shard 4 -o " + path("p.exr"), "JOB_COMPLETION_INDEX=4 ");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("gives part 4 of 4, which does not exist"), std::string::npos) << r.output;
  r = run(kStill + "--shard 4 -o " + path("p.exr"), "SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=3 ");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("$SLURM_ARRAY_TASK_COUNT is 3"), std::string::npos) << r.output;
  r = run(kStill + "--aov depth -o " + path("d.exr"), "JOB_COMPLETION_INDEX=1 ");
  EXPECT_EQ(r.exitCode, 0) << "without --shard N, Kubernetes' index alone does not split the job: " << r.output;
  r = run("render atrium --size 16x8 --aov depth --shard 0/2 -o " + path("d.exr"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("has one sample per pixel"), std::string::npos) << r.output;
}

TEST_F(Cli, PartsOfASequenceTakeTurnsAndReRunsResume) {
  const std::string seq = "render atrium --size 24x16 --frames 0:4 --fps 4 -o " + path("f_%02d.png");
  Result r = run(seq + " --shard 1/2", "JOB_COMPLETION_INDEX=0 ");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(path("f_01.png")));
  EXPECT_TRUE(std::filesystem::exists(path("f_03.png")));
  EXPECT_FALSE(std::filesystem::exists(path("f_00.png")));
  r = run(seq + " --shard 2", "JOB_COMPLETION_INDEX=0 ");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("part 0/2 ($JOB_COMPLETION_INDEX of --shard 2"), std::string::npos) << r.output;
  // Every frame as a render of the whole sequence makes it.
  r = run("render atrium --size 24x16 --frames 0:4 --fps 4 -o " + path("whole_%02d.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  for (const char* f : {"00", "01", "02", "03", "04"})
    EXPECT_EQ(readAll(path(std::string("f_") + f + ".png")), readAll(path(std::string("whole_") + f + ".png"))) << f;
  // A re-run finds its frames finished: exit 3, files untouched. One truncated frame, or one from
  // another job, is rendered again.
  const auto written = std::filesystem::last_write_time(path("f_01.png"));
  r = run(seq + " --shard 1/2");
  EXPECT_EQ(r.exitCode, 3) << r.output;
  EXPECT_NE(r.output.find("nothing to do"), std::string::npos) << r.output;
  EXPECT_EQ(std::filesystem::last_write_time(path("f_01.png")), written);
  const std::string frame3 = readAll(path("f_03.png"));
  std::filesystem::resize_file(path("f_03.png"), frame3.size() - 20);
  std::filesystem::copy_file(path("whole_00.png"), path("f_01.png"), std::filesystem::copy_options::overwrite_existing);
  r = run(seq + " --shard 1/2");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("wrote " + path("f_03.png")), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("wrote " + path("f_01.png")), std::string::npos) << r.output;
  EXPECT_EQ(readAll(path("f_03.png")), frame3);
  EXPECT_EQ(readAll(path("f_01.png")), readAll(path("whole_01.png")));
  // More parts than frames: a part with none has nothing to do.
  r = run(seq + " --shard 6/8");
  EXPECT_EQ(r.exitCode, 3) << r.output;
  // A still's part resumes too, unless it holds other samples than asked now.
  r = run(kStill + "--shard 0/2 -o " + path("p.exr"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run(kStill + "--shard 0/2 -o " + path("p.exr"));
  EXPECT_EQ(r.exitCode, 3) << r.output;
  r = run(kStill + "--shard 0/3 -o " + path("p.exr"));
  EXPECT_EQ(r.exitCode, 0) << r.output;
}

// A turntable as a camera path: a frame between two keys is the camera halfway, a frame past the
// last key holds it, and a broken file is refused at its line.
TEST_F(Cli, CameraPathsInterpolateTheirKeysAndErrorsNameTheLine) {
  std::ofstream(path("turn.txt")) << "# a quarter turn, then a hold\n0 0,3,12,0,2,0,45\n\n1 12,3,0,0,2,0,45  # side\n";
  const std::string base = "render atrium --size 32x18 --aov depth ";
  Result r = run(base + "--camera-path " + path("turn.txt") + " --frames 2:6:2 --fps 4 --shard 0/1 -o " + path("p_%d.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run(base + "--time 0.5 --camera 6,3,6,0,2,0,45 -o " + path("halfway.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = run(base + "--time 1.5 --camera 12,3,0,0,2,0,45 -o " + path("held.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(readAll(path("p_2.pfm")), readAll(path("halfway.pfm")));
  EXPECT_EQ(readAll(path("p_6.pfm")), readAll(path("held.pfm")));
  EXPECT_NE(readAll(path("p_2.pfm")), readAll(path("p_4.pfm")));
  std::ofstream(path("bad.txt")) << "0 0,3,12,0,2,0,45\n0.5 0,3,12,0,3,12,45\n";
  r = run(base + "--camera-path " + path("bad.txt") + " -o " + path("x.pfm"));
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("bad.txt:2: the camera eye and target coincide"), std::string::npos) << r.output;
  std::ofstream(path("late.txt")) << "1 0,3,12,0,2,0,45\n0.5 0,3,11,0,2,0,45\n";
  r = run(base + "--camera-path " + path("late.txt") + " -o " + path("x.pfm"));
  EXPECT_NE(r.output.find("late.txt:2: the times must increase"), std::string::npos) << r.output;
  r = run(base + "--camera-path " + path("turn.txt") + " --camera 0,1,2,0,0,0,40 -o " + path("x.pfm"));
  EXPECT_EQ(r.exitCode, 2) << r.output;
}

}  // namespace
}  // namespace rtwave
