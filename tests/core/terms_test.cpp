#include "coplan/terms.hpp"

#include <gtest/gtest.h>

namespace coplan {
namespace {

TEST(Terms, ParsesEveryNameAndRefusesUnknown) {
  for (const auto& n : TermNames()) {
    Term t;
    ASSERT_TRUE(ParseTerm(n, &t)) << n;
    EXPECT_EQ(TermName(t), n);
  }
  Term t;
  EXPECT_FALSE(ParseTerm("laplace", &t));
}

TEST(Terms, JacobianMatchesFiniteDifferences) {
  // Central differences with h = 1e-6 on O(1) inputs: truncation ~h^2, round-off ~1e-10.
  constexpr double kTol = 1e-6;
  const LocalState s{1.3, -0.7, 0.4, 2.1};
  for (const auto& n : TermNames()) {
    Term t;
    ParseTerm(n, &t);
    const auto J = TermJacobian(t, s);
    for (int c = 0; c < 4; ++c) {
      LocalState p = s, m = s;
      double* pp[] = {&p.z, &p.zx, &p.zy, &p.lap};
      double* mm[] = {&m.z, &m.zx, &m.zy, &m.lap};
      *pp[c] += 1e-6;
      *mm[c] -= 1e-6;
      EXPECT_NEAR(J[c], (EvalTerm(t, p) - EvalTerm(t, m)) / 2e-6, kTol) << n << " component " << c;
    }
  }
}

}  // namespace
}  // namespace coplan
