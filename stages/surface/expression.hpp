// Model expressions for response surfaces: "a + b*v + c*theta + d*v^2 + e*theta^2", "inv_logit(a + b*v)", ...
//
// Grammar: sums and differences of products and quotients of powers ('^', right-associative, binds tighter
// than a unary minus: -v^2 = -(v^2)), numbers, parentheses, named variables, named coefficients and the
// functions exp, log, sqrt, logistic (= inv_logit). Identifiers that are not variables (nor functions) are
// the coefficients, in order of first appearance. A model linear in its coefficients is detected and split
// into basis terms.
//
// Evaluation is a template over the number type, so that the same tree runs on double, long double and
// ceres::Jet.
#pragma once
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace dpiflow::surface {

// A parse error: message and the 1-based column where it was found.
class ExpressionError : public std::runtime_error {
 public:
  ExpressionError(const std::string& msg, int column)
      : std::runtime_error("column " + std::to_string(column) + ": " + msg), column_(column) {}
  int column() const { return column_; }

 private:
  int column_;
};

enum class Op : std::uint8_t { Num, Var, Coef, Add, Sub, Mul, Div, Pow, Neg, Exp, Log, Sqrt, Logistic };

struct Node {
  Op op = Op::Num;
  double value = 0;    // Num
  int index = -1;      // Var: variable index; Coef: coefficient index
  int a = -1, b = -1;  // children (node ids)
};

namespace detail {
template <class T>
T ipow(T x, int n) {
  bool neg = n < 0;
  unsigned m = neg ? unsigned(-n) : unsigned(n);
  T r = T(1), p = x;
  while (m) {
    if (m & 1u) r = r * p;
    m >>= 1u;
    if (m) p = p * p;
  }
  return neg ? T(1) / r : r;
}
}  // namespace detail

class Expression {
 public:
  // Parse `text`; identifiers found in `variables` are variables, the others coefficients. Throws
  // ExpressionError.
  static Expression parse(const std::string& text, const std::vector<std::string>& variables);

  const std::string& text() const { return text_; }
  const std::vector<std::string>& variables() const { return variables_; }        // as given to parse
  const std::vector<std::string>& coefficients() const { return coefficients_; }  // in order of appearance
  std::vector<bool> variables_used() const;  // which of variables() the model mentions
  int root() const { return root_; }
  const std::vector<Node>& nodes() const { return nodes_; }

  // Linear in the coefficients: model = offset(x) + sum_j coef_j * basis_j(x).
  bool linear() const { return linear_; }
  int offset_node() const { return offset_; }                     // -1 if no offset term
  const std::vector<int>& basis_nodes() const { return basis_; }  // one per coefficient (linear models only)
  std::string node_text(int node) const;                          // a readable form of a sub-expression

  // Evaluate node `n` (default: the whole model) at variables x and coefficients c.
  template <class T, class X>
  T eval(const X* x, const T* c, int n = -2) const {
    if (n == -2) n = root_;
    const Node& nd = nodes_[std::size_t(n)];
    using std::exp, std::log, std::sqrt, std::pow;
    switch (nd.op) {
      case Op::Num:
        return T(nd.value);
      case Op::Var:
        return T(x[nd.index]);
      case Op::Coef:
        return c[nd.index];
      case Op::Add:
        return eval<T>(x, c, nd.a) + eval<T>(x, c, nd.b);
      case Op::Sub:
        return eval<T>(x, c, nd.a) - eval<T>(x, c, nd.b);
      case Op::Mul:
        return eval<T>(x, c, nd.a) * eval<T>(x, c, nd.b);
      case Op::Div:
        return eval<T>(x, c, nd.a) / eval<T>(x, c, nd.b);
      case Op::Neg:
        return -eval<T>(x, c, nd.a);
      case Op::Pow: {
        const Node& e = nodes_[std::size_t(nd.b)];
        if (e.op == Op::Num && e.value == std::round(e.value) && std::fabs(e.value) <= 64)
          return detail::ipow(eval<T>(x, c, nd.a), int(e.value));
        return pow(eval<T>(x, c, nd.a), eval<T>(x, c, nd.b));
      }
      case Op::Exp:
        return exp(eval<T>(x, c, nd.a));
      case Op::Log:
        return log(eval<T>(x, c, nd.a));
      case Op::Sqrt:
        return sqrt(eval<T>(x, c, nd.a));
      case Op::Logistic:
        return T(1) / (T(1) + exp(-eval<T>(x, c, nd.a)));
    }
    return T(0);
  }

 private:
  int add(Node n);
  void analyse_linearity();

  std::string text_;
  std::vector<std::string> variables_, coefficients_;
  std::vector<Node> nodes_;
  int root_ = -1;
  bool linear_ = false;
  int offset_ = -1;
  std::vector<int> basis_;

  friend class Parser;
  friend struct LinearForm;
};

}  // namespace dpiflow::surface
