#include "dhosmc/io/design_file.hpp"
#include "dhosmc/io/files.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "dhosmc/error.hpp"
#include "dhosmc/input.hpp"
#include "dhosmc/io/input_file.hpp"

namespace dhosmc {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "dhosmc_design_file_" + name;
}

TEST(DesignFile, RoundTripIsExact) {
  Design d = to_design(design_homogeneous(3, 2.0));
  d.margins["X"] = 1.25e-3;
  d.solver = SolverInfo{"solved", 0, 0.5};
  d.objective = "trace";
  d.T = Matrix::Identity(3, 3);
  (*d.T)(0, 2) = -0.1;  // not symmetric: coordinates, not a quadratic form
  const Design e = design_from_json_string(design_to_json_string(d), "test");
  EXPECT_EQ(e.kind, "homogeneous");
  EXPECT_EQ(e.n, 3);
  EXPECT_EQ(e.K, d.K);
  EXPECT_EQ(e.P, d.P);
  ASSERT_TRUE(e.X && e.Y && e.rho && e.solver && e.objective);
  EXPECT_EQ(*e.X, *d.X);
  EXPECT_EQ(*e.Y, *d.Y);
  EXPECT_EQ(*e.rho, 2.0);
  EXPECT_EQ(e.margins.at("X"), 1.25e-3);
  EXPECT_EQ(e.solver->status, "solved");
  EXPECT_EQ(*e.objective, "trace");
  ASSERT_TRUE(e.T);
  EXPECT_EQ(*e.T, *d.T);
  EXPECT_FALSE(e.rho1);
}

TEST(DesignFile, FileRoundTripAndOrderCheck) {
  const std::string path = temp_path("ok.json");
  write_file_atomically(path, design_to_json_string(to_design(design_homogeneous(2, 1.0))));
  EXPECT_EQ(read_design_file(path, 2).K(0), -5.5);
  EXPECT_EQ(read_design_file(path).n, 2);
  try {
    read_design_file(path, 3);
    FAIL() << "order mismatch accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("expected order 3"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

void expect_rejected(const std::string& text, const std::string& needle) {
  try {
    design_from_json_string(text, "T");
    FAIL() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(DesignFile, RejectsBadContent) {
  expect_rejected("{", "malformed JSON");
  expect_rejected("[1]", "JSON object");
  expect_rejected(R"({"kind":"lmi","n":2,"K":[1,2]})", "missing key \"P\"");
  expect_rejected(R"({"kind":"x","n":2,"K":[1,2],"P":[[1,0],[0,1]]})", "\"kind\"");
  expect_rejected(R"({"kind":"lmi","n":0,"K":[],"P":[]})",
                  "\"n\" must be an integer >= 1 and <= 20, got 0");
  expect_rejected(R"({"kind":"lmi","n":2,"K":[1],"P":[[1,0],[0,1]]})", "\"K\"");
  expect_rejected(R"({"kind":"lmi","n":2,"K":[1,2],"P":[[1,0],[0]]})", "\"P[1]\"");
  expect_rejected(R"({"kind":"lmi","n":2,"K":[1,2],"P":[[1,1],[0,1]]})", "not symmetric");
  expect_rejected(R"({"kind":"lmi","n":2,"K":[1,"a"],"P":[[1,0],[0,1]]})", "K[1]");
  expect_rejected(R"({"kind":"lmi","n":2,"K":[1,2],"P":[[1,0],[0,1]],"rho1":"a"})", "rho1");
}

TEST(DesignFile, MissingFileNamesIt) {
  try {
    read_design_file("/nonexistent/dir/design.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/design.json"), std::string::npos);
  }
}

TEST(DesignFile, AtomicWriteLeavesNothingOnFailure) {
  EXPECT_THROW(write_file_atomically("/nonexistent/dir/out.json", "x"), InputError);
  std::ifstream f("/nonexistent/dir/out.json.tmp");
  EXPECT_FALSE(f.good());
}

// Numbers are range-checked where they are read (issue #14): integers before narrowing, every
// number finite with |x| <= 1e150.
TEST(DesignFile, IntegersAreCheckedBeforeNarrowing) {
  // 2^32 + 3: get<int>() would give 3, a valid order.
  expect_rejected(R"({"kind":"lmi","n":4294967299,"K":[1,2,3],"P":[[1,0,0],[0,1,0],[0,0,1]]})",
                  "\"n\" must be an integer >= 1 and <= 20, got 4294967299");
  expect_rejected(R"({"kind":"lmi","n":18446744073709551615,"K":[1],"P":[[1]]})",
                  "\"n\" must be an integer >= 1 and <= 20, got 18446744073709551615");
  expect_rejected(R"({"kind":"lmi","n":-4294967293,"K":[1,2,3],"P":[[1,0,0],[0,1,0],[0,0,1]]})",
                  "\"n\" must be an integer >= 1 and <= 20, got -4294967293");
  expect_rejected(R"({"kind":"lmi","n":3.0,"K":[1,2,3],"P":[[1,0,0],[0,1,0],[0,0,1]]})",
                  "\"n\" must be an integer");
  expect_rejected(R"({"kind":"lmi","n":1,"K":[1],"P":[[1]],"solver":{"code":4294967296}})",
                  "\"solver.code\" must be an integer >= -2147483648 and <= 2147483647, got "
                  "4294967296");
}

TEST(DesignFile, NumbersAreBoundedSoThatNothingOverflows) {
  // P = 1e308·I: its eigenvalues, PG + GP and zᵀPz overflow; refused naming the entry.
  expect_rejected(R"({"kind":"lmi","n":2,"K":[1,2],"P":[[1e308,0],[0,1e308]]})",
                  "design T: \"P[0][0]\" must be a finite number of magnitude <= 1e150, got "
                  "1e308");
  expect_rejected(R"({"kind":"lmi","n":2,"K":[-1e151,2],"P":[[1,0],[0,1]]})",
                  "\"K[0]\" must be a finite number of magnitude <= 1e150, got -1e151");
  expect_rejected(R"({"kind":"lmi","n":1,"K":[1],"P":[[1]],"rho1":1e200})", "\"rho1\" must be");
  expect_rejected(R"({"kind":"lmi","n":1,"K":[1],"P":[[1]],"margins":{"X":1e300}})",
                  "\"margins.X\" must be");
  // JSON has no inf/NaN; 1e400 is out of the double range: all malformed, never a number.
  expect_rejected(R"({"kind":"lmi","n":1,"K":[1e400],"P":[[1]]})", "malformed JSON");
  expect_rejected(R"({"kind":"lmi","n":1,"K":[NaN],"P":[[1]]})", "malformed JSON");
  expect_rejected(R"({"kind":"lmi","n":1,"K":[Infinity],"P":[[1]]})", "malformed JSON");
  // At the bound: accepted.
  const Design d =
      design_from_json_string(R"({"kind":"lmi","n":1,"K":[-1e150],"P":[[1e150]]})", "test");
  EXPECT_EQ(d.P(0, 0), 1e150);
}

TEST(DesignFile, ReadsAreBounded) {
  try {
    read_design_file("/dev/zero");  // was read forever
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("design file \"/dev/zero\" is not a regular file"),
              std::string::npos)
        << e.what();
  }
  const std::string big = temp_path("big.json");
  {
    std::ofstream out(big, std::ios::binary);
    out << std::string(kMaxInputFileBytes + 1, ' ');
  }
  try {
    read_design_file(big);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 16 MiB"), std::string::npos)
        << e.what();
  }
  std::remove(big.c_str());
}

}  // namespace
}  // namespace dhosmc
