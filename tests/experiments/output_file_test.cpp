// write_out_file and check_out_file called directly: what a command-line test cannot time.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "experiments/cli.hpp"
#include "experiments/commands.hpp"

namespace brickyard {
namespace {

namespace fs = std::filesystem;

void write_text(const std::string& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  if (!out.flush()) throw std::runtime_error("write failed");
}

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(WriteOutFile, WithoutReplaceAFileThatAppearedMeanwhileIsKeptAndTheResultSetAside) {
  const testing::TempDir dir;
  const std::string out = (dir.path() / "out.json").string();
  check_out_file("--out", out, false);
  dir.write("out.json", "another run's");  // appears after the check, as a second run's would
  try {
    write_out_file("--out", out, false, [](const std::string& f) { write_text(f, "mine"); });
    FAIL() << "the other run's file was replaced";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the file appeared while this ran"), std::string::npos) << m;
    const auto at = m.find("this result is in ");
    ASSERT_NE(at, std::string::npos) << m;
    const std::string kept = m.substr(at + 18, m.find(" (pass --force") - at - 18);
    EXPECT_EQ(testing::read_file(kept), "mine");
  }
  EXPECT_EQ(testing::read_file(out), "another run's");
  // With replace the file is replaced, and nothing else is left in the folder but the set-aside result.
  write_out_file("--out", out, true, [](const std::string& f) { write_text(f, "mine again"); });
  EXPECT_EQ(testing::read_file(out), "mine again");
  EXPECT_EQ(names_in(dir.path()).size(), 2u);
}

TEST(WriteOutFile, AFailedWriteLeavesTheEarlierFileAndNoTemporary) {
  const testing::TempDir dir;
  const std::string out = dir.write("out.json", "earlier");
  EXPECT_THROW(write_out_file("--out", out, true,
                              [](const std::string& f) {
                                write_text(f, "half");
                                throw std::runtime_error("disk full");
                              }),
               InputError);
  EXPECT_EQ(testing::read_file(out), "earlier");
  EXPECT_EQ(names_in(dir.path()), (std::vector<std::string>{"out.json"}));
}

}  // namespace
}  // namespace brickyard
