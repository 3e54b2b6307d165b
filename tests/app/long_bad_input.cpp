// Bad input whose answer takes minutes to find: a one-day segment whose
// touchdown anchor cannot converge is still exit code 2 and one line naming
// the key (about 2 minutes: the anchor integrates the whole day 30 times).
#include <catch2/catch.hpp>
#include <filesystem>

#include "exit_code_support.hpp"

TEST_CASE("a segment of 86400 s whose anchor cannot converge is exit code 2 naming the key", "[app][exit]") {
  const auto dir = std::filesystem::temp_directory_path() / "hybridnav_exit_anchor";
  std::filesystem::remove_all(dir);
  const hybridnav_test::ProgramResult r =
      hybridnav_test::runProgram({"run", "--quiet", "--out", "o", "--set", "trajectory.segments.2.duration_s=86400"}, dir);
  INFO(r.err);
  CHECK(r.exit_code == 2);
  CHECK(r.errLines() == 1);
  CHECK_THAT(r.err, Catch::Contains("lfbo_approach.yaml: key 'trajectory.anchor' = touchdown"));
  CHECK_FALSE(std::filesystem::exists(dir / "o"));
}
