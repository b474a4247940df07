#include "dhosmc/model/homogeneous_norm.hpp"

#include <gtest/gtest.h>

namespace dhosmc {
namespace {

Matrix paper_P() {
  Matrix P(3, 3);
  P << 60.2035, 14.0373, 1.1637, 14.0373, 3.4227, 0.3023, 1.1637, 0.3023, 0.0302;
  return P;
}

TEST(HomogeneousNorm, PaperPrintedP) {
  HomogeneousNorm V(paper_P());
  Vector y = Vector::Unit(3, 0);
  EXPECT_NEAR(V(y), 1.97971932913, 1e-10);
}

}  // namespace
}  // namespace dhosmc
