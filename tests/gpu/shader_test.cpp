#include <gtest/gtest.h>

#include "rtwave/gpu/shader.h"
#include "test_device.h"

namespace rtwave {
namespace {

using namespace gpu;

// Line 3, column 11: `undefinedThing` is not declared.
constexpr const char* kBadWgsl =
    "@compute @workgroup_size(1)\n"
    "fn main() {\n"
    "  let x = undefinedThing + 1u;\n"
    "}\n";

TEST(ShaderModule, ErrorCarriesLineAndColumn) {
  Device device = test::makeTestDevice();
  try {
    createShaderModule(device, kBadWgsl, "bad.wgsl");
    FAIL() << "expected ShaderError";
  } catch (const ShaderError& e) {
    ASSERT_FALSE(e.messages().empty());
    const ShaderMessage& m = e.messages().front();
    EXPECT_EQ(m.file, "bad.wgsl");
    EXPECT_EQ(m.line, 3u);
    EXPECT_EQ(m.column, 11u);
    EXPECT_NE(m.text.find("undefinedThing"), std::string::npos) << m.text;
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.wgsl:3:11: error:"), std::string::npos) << what;
    EXPECT_NE(what.find("let x = undefinedThing"), std::string::npos) << what;
  }
  device.throwIfError();  // the error was captured, not left in the uncaptured queue
}

// A generated module maps its lines back to the user's file.
TEST(ShaderModule, MapperReportsTheUsersFileAndLine) {
  Device device = test::makeTestDevice();
  const std::string prelude = "// generated prelude\nconst K: u32 = 1u;\n";  // 2 lines
  const std::string module = prelude + kBadWgsl;
  SourceMapper mapper = [](uint64_t line) {
    return line > 2 ? SourceLocation{"user.wgsl", line - 2, "user line"} : SourceLocation{"<prelude>", line, ""};
  };
  try {
    createShaderModule(device, module, "generated", mapper);
    FAIL() << "expected ShaderError";
  } catch (const ShaderError& e) {
    ASSERT_FALSE(e.messages().empty());
    EXPECT_EQ(e.messages().front().file, "user.wgsl");
    EXPECT_EQ(e.messages().front().line, 3u);
    EXPECT_NE(std::string(e.what()).find("user.wgsl:3:11: error:"), std::string::npos) << e.what();
  }
}

TEST(ShaderModule, ValidShaderCompiles) {
  Device device = test::makeTestDevice();
  ShaderModuleHandle module = createShaderModule(device, "@compute @workgroup_size(1) fn main() {}", "ok.wgsl");
  EXPECT_TRUE(static_cast<bool>(module));
}

}  // namespace
}  // namespace rtwave
