// The tool's options as a user mistypes them: every numeric option refuses what is not a finite number
// in its range with exit code 2 and one line naming it, and options that do not apply say so.
#include <gtest/gtest.h>

#include "cli/cli_support.h"

namespace rtwave {
namespace {

// Exit code 2, and one line starting "rtwave: --OPTION" that points to the subcommand's help.
void expectRefused(const std::string& args, const std::string& option, const std::string& says) {
  const Result r = run("render triangle --size 8x8 -o /tmp/rtwave-options-never-written.png " + args);
  EXPECT_EQ(r.exitCode, 2) << args << "\n" << r.output;
  EXPECT_EQ(ownLines(r.output), 1u) << args << "\n" << r.output;
  EXPECT_NE(r.output.find("rtwave: " + option + ": "), std::string::npos) << args << "\n" << r.output;
  EXPECT_NE(r.output.find(says), std::string::npos) << args << "\n" << r.output;
  EXPECT_NE(r.output.find("(see rtwave render --help)"), std::string::npos) << args << "\n" << r.output;
}

TEST(CliOptions, NonFiniteAndMalformedNumbersExit2NamingTheOption) {
  for (const char* option : {"--exposure", "--env-intensity", "--gpu-timeout", "--aperture", "--focus-distance", "--sun-angle"}) {
    expectRefused(std::string(option) + " nan", option, "not a finite number");
    expectRefused(std::string(option) + " inf", option, "not a finite number");
    expectRefused(std::string(option) + " abc", option, "\"abc\" is not a number");
  }
  expectRefused("--exposure 100", "--exposure", "100 is not in [-64, 64]");
  expectRefused("--max-depth 1.5", "--max-depth", "not a whole number");
  expectRefused("--spp 0", "--spp", "0 is not in [1, 65536]");
  expectRefused("--sun nan,0,0", "--sun", "not a finite number");
  expectRefused("--sun 0,0,0", "--sun", "the direction is zero");
  expectRefused("--env 1e39,0,0", "--env", "not a finite number");
  expectRefused("--env 1,2", "--env", "needs R,G,B");
  expectRefused("--env -1,0,0", "--env", "needs R,G,B");
}

TEST(CliOptions, TinyFiniteNumbersAreNumbers) {
  EXPECT_EQ(run("render triangle --size 8x8 --sun 1e-45,0,0 --env 1e-40,0,0 -o /tmp/rtwave-options-tiny.png").exitCode, 0);
}

TEST(CliOptions, VersionPrintsTheVersion) {
  const Result r = run("--version");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.rfind("rtwave 0.", 0), 0u) << r.output;
}

TEST_F(Cli, OptionsThatDoNotApplySayWhy) {
  Result r = run("render cubes:2 --size 8x8 --tonemap agx -o " + path("a.png"));
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("warning: --tonemap is ignored: stress.wgsl declares its own resolve"), std::string::npos) << r.output;
  r = run("render triangle --size 8x8 --aov depth --spp 4 -o " + path("d.pfm"));
  EXPECT_NE(r.output.find("warning: --spp is ignored: --aov"), std::string::npos) << r.output;
  r = run("render triangle --size 8x8 --exposure 2 -o " + path("l.exr"));
  EXPECT_NE(r.output.find("warning: --exposure is ignored: " + path("l.exr") + " holds linear radiance"), std::string::npos) << r.output;
  r = run("render triangle --size 8x8 -o " + path("quiet.png"));
  EXPECT_EQ(r.output.find("warning"), std::string::npos) << r.output;
}

// --time-limit: samples until the time after the first sample is spent, --spp capping them; a still's
// parts, whose sample ranges must not depend on the machine, refuse it.
TEST_F(Cli, TimeLimitSamplesForAsLongAsItSaysAndSppCapsIt) {
  const auto spp = [](const std::string& output) {
    const size_t at = output.find(" spp, ");
    const size_t from = output.rfind(", ", at) + 2;
    return at == std::string::npos ? -1 : std::stoi(output.substr(from, at - from));
  };
  Result r = run("render triangle --size 16x16 --time-limit 1 -o " + path("t.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_GT(spp(r.output), 3) << r.output;
  EXPECT_LT(spp(r.output), 1 << 20) << r.output;
  r = run("render triangle --size 16x16 --time-limit 1000 --spp 3 -o " + path("t3.pfm"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(spp(r.output), 3) << r.output;
  r = run("render triangle --size 16x16 --time-limit 1 --shard 0/2 -o " + path("part.exr"));
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.output.find("--time-limit makes the number of samples depend on the machine"), std::string::npos) << r.output;
  EXPECT_EQ(run("render triangle --time-limit 0 -o " + path("never.png")).exitCode, 2);
}

TEST_F(Cli, ProgressToALogIsPlainLines) {
  // Over a second of work (a cold start compiles shaders; a 256x256 path tracer frame on lavapipe
  // is slow enough either way), with stderr a pipe: no carriage returns.
  const Result r = run("render atrium --size 256x144 --spp 4 -o " + path("a.png"));
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(r.output.find('\r'), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[1 s]"), std::string::npos) << "no progress shown\n" << r.output;
}

}  // namespace
}  // namespace rtwave

namespace rtwave {
namespace {

TEST_F(Cli, ADepthBelowWhatTheProgramsLightingNeedsIsAWarning) {
  const Result r = run("render cubes:2 --program pathtracer --max-depth 1 --size 8x8 -o " + path("dark.png"));
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("warning: pathtracer.wgsl: --max-depth 1 is below the 2 rounds its lighting needs"), std::string::npos)
      << r.output;
  EXPECT_EQ(run("render cubes:2 --program pathtracer --max-depth 2 --size 8x8 -o " + path("lit.png")).output.find("lighting needs"),
            std::string::npos);
}

}  // namespace
}  // namespace rtwave
