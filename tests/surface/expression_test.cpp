// The model expression parser: precedence, errors with their column, linearity detection.
#include <gtest/gtest.h>

#include <cmath>

#include "stages/surface/expression.hpp"

using dpiflow::surface::Expression;
using dpiflow::surface::ExpressionError;

namespace {
double ev(const std::string& text, std::vector<double> x, std::vector<double> c = {}) {
  auto e = Expression::parse(text, {"v", "theta"});
  return e.eval<double>(x.data(), c.data());
}
}  // namespace

TEST(SurfaceExpression, PrecedenceAndAssociativity) {
  EXPECT_DOUBLE_EQ(ev("1 + 2*3", {0, 0}), 7);
  EXPECT_DOUBLE_EQ(ev("2^3^2", {0, 0}), 512);  // right-associative
  EXPECT_DOUBLE_EQ(ev("-v^2", {3, 0}), -9);    // ^ binds tighter than unary minus
  EXPECT_DOUBLE_EQ(ev("(1 + 2)*3", {0, 0}), 9);
  EXPECT_DOUBLE_EQ(ev("8/4/2", {0, 0}), 1);  // left-associative
  EXPECT_DOUBLE_EQ(ev("2^-1", {0, 0}), 0.5);
  EXPECT_DOUBLE_EQ(ev("1.5e1 - .5", {0, 0}), 14.5);
  EXPECT_NEAR(ev("exp(log(v)) + sqrt(theta)", {2.5, 16}), 6.5, 1e-14);
  EXPECT_DOUBLE_EQ(ev("logistic(0) + inv_logit(0)", {0, 0}), 1.0);
}

TEST(SurfaceExpression, CoefficientsAreTheNonVariableNamesInOrder) {
  auto e = Expression::parse("k0 + b*v + a*theta + b*v^2", {"v", "theta", "D"});
  ASSERT_EQ(e.coefficients(), (std::vector<std::string>{"k0", "b", "a"}));
  EXPECT_EQ(e.variables_used(), (std::vector<bool>{true, true, false}));
  std::vector<double> x = {2, 3, 0}, c = {1, 10, 100};
  EXPECT_DOUBLE_EQ(e.eval<double>(x.data(), c.data()), 1 + 20 + 300 + 40);
}

TEST(SurfaceExpression, ErrorsCarryTheColumn) {
  auto col = [](const std::string& text) {
    try {
      Expression::parse(text, {"v"});
    } catch (const ExpressionError& e) {
      return e.column();
    }
    return -1;
  };
  EXPECT_EQ(col("a + b*(v"), 9);   // missing ')' at the end
  EXPECT_EQ(col("a + * v"), 5);    // '*' where an operand is expected
  EXPECT_EQ(col("a + b) "), 6);    // unmatched ')'
  EXPECT_EQ(col("a + b $ v"), 7);  // bad character
  EXPECT_EQ(col(""), 1);
  EXPECT_EQ(col("exp v"), 5);  // function without '('
  EXPECT_EQ(col("a b"), 3);    // two operands in a row
}

TEST(SurfaceExpression, DetectsLinearModelsAndTheirBasis) {
  auto e = Expression::parse("a + b*v + c*theta + d*v^2 + e*theta^2 + f*v*theta", {"v", "theta"});
  ASSERT_TRUE(e.linear());
  ASSERT_EQ(e.basis_nodes().size(), 6u);
  std::vector<double> x = {3, 5};
  const double want[] = {1, 3, 5, 9, 25, 15};
  for (int j = 0; j < 6; ++j)
    EXPECT_DOUBLE_EQ(e.eval<double>(x.data(), static_cast<const double*>(nullptr), e.basis_nodes()[j]),
                     want[j]);
  EXPECT_EQ(e.offset_node(), -1);

  // Offsets, coefficient repeated in two terms, division by a variable expression, a function of the
  // variables.
  auto g = Expression::parse("1 + a*(v - 2)/theta - a*exp(theta) + 2*b", {"v", "theta"});
  ASSERT_TRUE(g.linear());
  std::vector<double> xg = {4, 2};
  EXPECT_DOUBLE_EQ(g.eval<double>(xg.data(), static_cast<const double*>(nullptr), g.offset_node()), 1);
  EXPECT_NEAR(g.eval<double>(xg.data(), static_cast<const double*>(nullptr), g.basis_nodes()[0]),
              1 - std::exp(2.0), 1e-13);
  EXPECT_DOUBLE_EQ(g.eval<double>(xg.data(), static_cast<const double*>(nullptr), g.basis_nodes()[1]), 2);

  for (const char* nl : {"inv_logit(a + b*v)", "a*b*v", "a + exp(b*v)", "v/a", "a^2 + v", "v^a"})
    EXPECT_FALSE(Expression::parse(nl, {"v"}).linear()) << nl;
}
