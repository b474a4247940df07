// The checks every reader shares (dhosmc/input.hpp): numbers in range, integers before narrowing,
// bounded reads of regular files only.
#include "dhosmc/input.hpp"
#include "dhosmc/io/input_file.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "../io/test_util.hpp"
#include "dhosmc/error.hpp"

namespace dhosmc {
namespace {

using testing::fresh_dir;
using testing::write_file;

std::string message(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(CheckedNumber, RefusesNonFiniteAndHugeNamingTheKey) {
  EXPECT_EQ(checked_number(-3.5, "a.b"), -3.5);
  EXPECT_EQ(checked_number(kMaxInputMagnitude, "a.b"), kMaxInputMagnitude);
  EXPECT_EQ(message([] { checked_number(kInf, "controller[2] \"s\": k"); }),
            "controller[2] \"s\": k must be a finite number of magnitude <= 1e150, got inf");
  EXPECT_EQ(message([] { checked_number(std::nan(""), "x"); }),
            "x must be a finite number of magnitude <= 1e150, got nan");
  EXPECT_EQ(message([] { checked_number(-1e308, "P[0][0]"); }),
            "P[0][0] must be a finite number of magnitude <= 1e150, got -1e308");
  EXPECT_EQ(message([] {
              checked_number(std::nextafter(kMaxInputMagnitude, kInf), "x");
            }).find("x must be"),
            0u);
}

TEST(CheckedNumber, RangesAndInfinityWhereAllowed) {
  EXPECT_EQ(message([] { checked_number(0.0, "eta", NumberRange::positive()); }),
            "eta must be a finite number > 0 and <= 1e150, got 0");
  EXPECT_EQ(checked_number(0.0, "d", NumberRange::non_negative()), 0.0);
  EXPECT_EQ(message([] { checked_number(-1.0, "d", NumberRange::non_negative()); }),
            "d must be a finite number >= 0 and <= 1e150, got -1");
  EXPECT_EQ(message([] { checked_number(1.0, "--chi", NumberRange::above(1.0)); }),
            "--chi must be a finite number > 1 and <= 1e150, got 1");
  EXPECT_EQ(message([] { checked_number(1e300, "--chi", NumberRange::above(1.0)); }),
            "--chi must be a finite number > 1 and <= 1e150, got 1e300");
  NumberRange v_max;
  v_max.allow_inf = true;
  EXPECT_EQ(checked_number(kInf, "v_max", v_max), kInf);
  EXPECT_NE(message([&] { checked_number(-kInf, "v_max", v_max); }).find("or inf, got -inf"),
            std::string::npos);
  EXPECT_NE(message([&] { checked_number(std::nan(""), "v_max", v_max); }), "(no error)");
}

TEST(CheckedInteger, ChecksBeforeNarrowing) {
  EXPECT_EQ(checked_integer(20, "plant.order", 1, 20), 20);
  EXPECT_EQ(message([] { checked_integer(4294967299LL, "plant.order", 1, 20); }),
            "plant.order must be an integer >= 1 and <= 20, got 4294967299");
  EXPECT_EQ(message([] {
              checked_integer(-1, "simulation.seed", 0, std::numeric_limits<std::int64_t>::max());
            }),
            "simulation.seed must be an integer >= 0, got -1");
}

TEST(ParseText, IntegersAndNumbersOfTheCommandLine) {
  EXPECT_EQ(parse_integer("7", "--order", 1, 20), 7);
  EXPECT_EQ(parse_integer("010", "--order", 1, 20), 10);  // decimal, not octal
  EXPECT_EQ(message([] { parse_integer("4294967299", "--order", 1, 20); }),
            "--order must be an integer >= 1 and <= 20, got 4294967299");
  EXPECT_EQ(message([] { parse_integer("99999999999999999999", "--order", 1, 20); }),
            "--order must be an integer >= 1 and <= 20, got 99999999999999999999");
  EXPECT_NE(message([] { parse_integer("3.5", "--order", 1, 20); }).find("got \"3.5\""),
            std::string::npos);
  EXPECT_NE(message([] { parse_integer("", "--order", 1, 20); }), "(no error)");
  EXPECT_EQ(parse_number("-2.5e3", "--x0[0]"), -2500.0);
  EXPECT_EQ(message([] { parse_number("nan", "--x0[0]"); }),
            "--x0[0] must be a finite number of magnitude <= 1e150, got nan");
  EXPECT_EQ(message([] { parse_number("inf", "--x0[1]"); }),
            "--x0[1] must be a finite number of magnitude <= 1e150, got inf");
  EXPECT_EQ(message([] { parse_number("1e400", "--x0[2]"); }),
            "--x0[2] must be a finite number of magnitude <= 1e150, got 1e400");
  EXPECT_EQ(message([] { parse_number("1x", "--x0[0]"); }), "--x0[0]: \"1x\" is not a number");
}

TEST(ReadInputFile, ReadsARegularFile) {
  const auto dir = fresh_dir("");
  write_file(dir / "a.toml", "x = 1\n");
  EXPECT_EQ(read_input_file((dir / "a.toml").string(), "scenario file"), "x = 1\n");
  write_file(dir / "empty", "");
  EXPECT_EQ(read_input_file((dir / "empty").string(), "f"), "");
}

TEST(ReadInputFile, RefusesDevicesFifosAndDirectoriesWithoutReading) {
  // /dev/zero would be read forever: refused by fstat before any read.
  EXPECT_EQ(message([] { read_input_file("/dev/zero", "design file \"/dev/zero\""); }),
            "design file \"/dev/zero\" is not a regular file (but a device, FIFO, socket or "
            "directory); inputs must be regular files of at most 16 MiB (16777216 bytes)");
  const auto dir = fresh_dir("");
  EXPECT_NE(message([&] { read_input_file(dir.string(), "d"); }).find("is not a regular file"),
            std::string::npos);
  // A FIFO without a writer: opening it must not block, and it is refused.
  const auto fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(message([&] { read_input_file(fifo.string(), "f"); }).find("is not a regular file"),
            std::string::npos);
  EXPECT_EQ(message([&] { read_input_file((dir / "missing").string(), "f \"missing\""); }),
            "f \"missing\" cannot be opened (No such file or directory)");
}

TEST(ReadInputFile, RefusesFilesAboveTheLimit) {
  const auto dir = fresh_dir("");
  write_file(dir / "big", std::string(kMaxInputFileBytes + 1, ' '));
  EXPECT_EQ(message([&] { read_input_file((dir / "big").string(), "scenario file \"big\""); }),
            "scenario file \"big\" has 16777217 bytes, more than the limit of 16 MiB (16777216 "
            "bytes)");
  write_file(dir / "at_limit", std::string(kMaxInputFileBytes, ' '));
  EXPECT_EQ(read_input_file((dir / "at_limit").string(), "f").size(), kMaxInputFileBytes);
  // A smaller limit: the same check, so that the limit is a parameter, not a constant inside.
  write_file(dir / "five", "12345");
  EXPECT_NE(message([&] { read_input_file((dir / "five").string(), "f", 4); }).find("more than"),
            std::string::npos);
}

TEST(ReadInputFile, ProcFilesOfSizeZeroAreReadToTheEnd) {
  // Regular files whose st_size is 0 (procfs) are read until EOF, still bounded by the limit.
  if (::access("/proc/self/status", R_OK) != 0) GTEST_SKIP() << "no procfs";
  EXPECT_NE(read_input_file("/proc/self/status", "f").find("Name:"), std::string::npos);
}

}  // namespace
}  // namespace dhosmc
