#include <gtest/gtest.h>
TEST(NoAllocation, Placeholder) { SUCCEED(); }
