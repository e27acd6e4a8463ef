#include "stages/surface/expression.hpp"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <sstream>

namespace dpiflow::surface {

int Expression::add(Node n) {
  nodes_.push_back(n);
  return int(nodes_.size()) - 1;
}

std::vector<bool> Expression::variables_used() const {
  std::vector<bool> used(variables_.size(), false);
  for (const auto& n : nodes_)
    if (n.op == Op::Var) used[std::size_t(n.index)] = true;
  return used;
}

// ---- parser (recursive descent) ---------------------------------------------------------------------------
class Parser {
 public:
  Parser(Expression& e, const std::string& s) : e_(e), s_(s) {}

  int parse() {
    skip();
    if (pos_ >= s_.size()) throw ExpressionError("empty model expression", 1);
    int n = sum();
    skip();
    if (pos_ < s_.size()) {
      if (s_[pos_] == ')') throw ExpressionError("unmatched ')'", col());
      throw ExpressionError(std::string("unexpected '") + s_[pos_] + "' (expected an operator + - * / ^)",
                            col());
    }
    return n;
  }

 private:
  int col() const { return int(pos_) + 1; }
  void skip() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  bool accept(char c) {
    skip();
    if (pos_ < s_.size() && s_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool next_is(char c) {
    skip();
    return pos_ < s_.size() && s_[pos_] == c;
  }
  int bin(Op op, int a, int b) { return e_.add(Node{op, 0, -1, a, b}); }

  int sum() {
    int n = product();
    for (;;) {
      if (accept('+'))
        n = bin(Op::Add, n, product());
      else if (accept('-'))
        n = bin(Op::Sub, n, product());
      else
        return n;
    }
  }
  int product() {
    int n = unary();
    for (;;) {
      if (accept('*'))
        n = bin(Op::Mul, n, unary());
      else if (accept('/'))
        n = bin(Op::Div, n, unary());
      else
        return n;
    }
  }
  int unary() {
    if (accept('-')) return e_.add(Node{Op::Neg, 0, -1, unary(), -1});
    if (accept('+')) return unary();
    return power();
  }
  int power() {
    int base = primary();
    if (accept('^')) return bin(Op::Pow, base, unary());  // right-associative; 2^-1 allowed
    return base;
  }
  int primary() {
    skip();
    if (pos_ >= s_.size())
      throw ExpressionError("unexpected end of expression (expected a number, name or '(')", col());
    char c = s_[pos_];
    if (c == '(') {
      std::size_t open = pos_;
      ++pos_;
      int n = sum();
      if (!accept(')'))
        throw ExpressionError("missing ')' for the '(' at column " + std::to_string(open + 1), col());
      return n;
    }
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '.') {
      const char* begin = s_.c_str() + pos_;
      char* end = nullptr;
      double v = std::strtod(begin, &end);
      if (end == begin) throw ExpressionError("bad number", col());
      pos_ += std::size_t(end - begin);
      return e_.add(Node{Op::Num, v, -1, -1, -1});
    }
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t start = pos_;
      while (pos_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[pos_])) || s_[pos_] == '_'))
        ++pos_;
      std::string name = s_.substr(start, pos_ - start);
      static const std::map<std::string, Op> funcs = {{"exp", Op::Exp},
                                                      {"log", Op::Log},
                                                      {"sqrt", Op::Sqrt},
                                                      {"logistic", Op::Logistic},
                                                      {"inv_logit", Op::Logistic}};
      auto f = funcs.find(name);
      if (f != funcs.end()) {
        if (!accept('(')) throw ExpressionError("function '" + name + "' needs '(' after its name", col());
        int arg = sum();
        if (!accept(')')) throw ExpressionError("missing ')' after the argument of '" + name + "'", col());
        return e_.add(Node{f->second, 0, -1, arg, -1});
      }
      if (next_is('(')) {
        std::string known;
        for (const auto& [fn, op] : funcs) known += (known.empty() ? "" : ", ") + fn;
        throw ExpressionError("unknown function '" + name + "' (known functions: " + known + ")",
                              int(start) + 1);
      }
      auto v = std::find(e_.variables_.begin(), e_.variables_.end(), name);
      if (v != e_.variables_.end()) return e_.add(Node{Op::Var, 0, int(v - e_.variables_.begin()), -1, -1});
      auto k = std::find(e_.coefficients_.begin(), e_.coefficients_.end(), name);
      int idx = int(k - e_.coefficients_.begin());
      if (k == e_.coefficients_.end()) e_.coefficients_.push_back(name);
      return e_.add(Node{Op::Coef, 0, idx, -1, -1});
    }
    if (c == ')') throw ExpressionError("unexpected ')' (expected a number, name or '(')", col());
    throw ExpressionError(std::string("unexpected character '") + c + "'", col());
  }

  Expression& e_;
  const std::string& s_;
  std::size_t pos_ = 0;
};

// ---- linearity: every sub-expression as offset(x) + sum_j coef_j * basis_j(x), or "not linear" ------------
struct LinearForm {
  bool ok = true;
  int offset = -1;           // node id of the coefficient-free part, -1 = 0
  std::map<int, int> terms;  // coefficient index -> basis node id
  bool pure() const { return ok && terms.empty(); }
};

namespace {

struct Builder {
  Expression& e;
  std::vector<Node>& nodes;
  int add(Op op, int a, int b) {
    nodes.push_back(Node{op, 0, -1, a, b});
    return int(nodes.size()) - 1;
  }
  int num(double v) {
    nodes.push_back(Node{Op::Num, v, -1, -1, -1});
    return int(nodes.size()) - 1;
  }
  // a + b with -1 meaning zero
  int plus(int a, int b) { return a < 0 ? b : b < 0 ? a : add(Op::Add, a, b); }
  int minus(int a, int b) { return b < 0 ? a : a < 0 ? add(Op::Neg, b, -1) : add(Op::Sub, a, b); }
  int times(int a, int b) {
    if (a < 0 || b < 0) return -1;
    if (nodes[std::size_t(a)].op == Op::Num && nodes[std::size_t(a)].value == 1) return b;
    if (nodes[std::size_t(b)].op == Op::Num && nodes[std::size_t(b)].value == 1) return a;
    return add(Op::Mul, a, b);
  }

  LinearForm form(int n) {
    const Node nd = nodes[std::size_t(n)];
    LinearForm f;
    switch (nd.op) {
      case Op::Num:
      case Op::Var:
        f.offset = n;
        return f;
      case Op::Coef:
        f.terms[nd.index] = num(1);
        return f;
      case Op::Add:
      case Op::Sub: {
        LinearForm a = form(nd.a), b = form(nd.b);
        if (!a.ok || !b.ok) return LinearForm{false, -1, {}};
        bool sub = nd.op == Op::Sub;
        f.offset = sub ? minus(a.offset, b.offset) : plus(a.offset, b.offset);
        f.terms = a.terms;
        for (auto [k, v] : b.terms) {
          auto it = f.terms.find(k);
          int prev = it == f.terms.end() ? -1 : it->second;
          f.terms[k] = sub ? minus(prev, v) : plus(prev, v);
        }
        return f;
      }
      case Op::Neg: {
        LinearForm a = form(nd.a);
        if (!a.ok) return a;
        f.offset = a.offset < 0 ? -1 : add(Op::Neg, a.offset, -1);
        for (auto [k, v] : a.terms) f.terms[k] = add(Op::Neg, v, -1);
        return f;
      }
      case Op::Mul: {
        LinearForm a = form(nd.a), b = form(nd.b);
        if (!a.ok || !b.ok || (!a.terms.empty() && !b.terms.empty())) return LinearForm{false, -1, {}};
        if (!a.pure()) std::swap(a, b);  // a is coefficient-free now
        if (a.offset < 0) return f;      // 0 * anything
        f.offset = times(a.offset, b.offset);
        for (auto [k, v] : b.terms) f.terms[k] = times(a.offset, v);
        return f;
      }
      case Op::Div: {
        LinearForm a = form(nd.a), b = form(nd.b);
        if (!a.ok || !b.pure()) return LinearForm{false, -1, {}};
        if (b.offset < 0) return LinearForm{false, -1, {}};  // division by zero literal
        f.offset = a.offset < 0 ? -1 : add(Op::Div, a.offset, b.offset);
        for (auto [k, v] : a.terms) f.terms[k] = add(Op::Div, v, b.offset);
        return f;
      }
      case Op::Pow: {
        LinearForm a = form(nd.a), b = form(nd.b);
        if (a.pure() && b.pure()) {
          f.offset = n;
          return f;
        }
        // coef^1 is linear; anything else with a coefficient is not
        const Node& ex = nodes[std::size_t(nd.b)];
        if (ex.op == Op::Num && ex.value == 1 && a.ok) return a;
        return LinearForm{false, -1, {}};
      }
      case Op::Exp:
      case Op::Log:
      case Op::Sqrt:
      case Op::Logistic: {
        LinearForm a = form(nd.a);
        if (!a.pure()) return LinearForm{false, -1, {}};
        f.offset = n;
        return f;
      }
    }
    return LinearForm{false, -1, {}};
  }
};

}  // namespace

void Expression::analyse_linearity() {
  Builder b{*this, nodes_};
  LinearForm f = b.form(root_);
  linear_ = f.ok;
  basis_.clear();
  offset_ = -1;
  if (!linear_) return;
  offset_ = f.offset;
  for (std::size_t j = 0; j < coefficients_.size(); ++j) {
    auto it = f.terms.find(int(j));
    basis_.push_back(it == f.terms.end() ? b.num(0) : it->second);
  }
}

Expression Expression::parse(const std::string& text, const std::vector<std::string>& variables) {
  Expression e;
  e.text_ = text;
  e.variables_ = variables;
  Parser p(e, text);
  e.root_ = p.parse();
  e.analyse_linearity();
  return e;
}

std::string Expression::node_text(int n) const {
  const Node& nd = nodes_[std::size_t(n)];
  auto wrap = [this](int c) {
    Op o = nodes_[std::size_t(c)].op;
    std::string t = node_text(c);
    return (o == Op::Add || o == Op::Sub || o == Op::Neg) ? "(" + t + ")" : t;
  };
  switch (nd.op) {
    case Op::Num: {
      std::ostringstream os;
      os.precision(17);
      os << nd.value;
      return os.str();
    }
    case Op::Var:
      return variables_[std::size_t(nd.index)];
    case Op::Coef:
      return coefficients_[std::size_t(nd.index)];
    case Op::Add:
      return node_text(nd.a) + " + " + node_text(nd.b);
    case Op::Sub:
      return node_text(nd.a) + " - " + wrap(nd.b);
    case Op::Mul:
      return wrap(nd.a) + "*" + wrap(nd.b);
    case Op::Div:
      return wrap(nd.a) + "/" + wrap(nd.b);
    case Op::Pow:
      return wrap(nd.a) + "^" + wrap(nd.b);
    case Op::Neg:
      return "-" + wrap(nd.a);
    case Op::Exp:
      return "exp(" + node_text(nd.a) + ")";
    case Op::Log:
      return "log(" + node_text(nd.a) + ")";
    case Op::Sqrt:
      return "sqrt(" + node_text(nd.a) + ")";
    case Op::Logistic:
      return "inv_logit(" + node_text(nd.a) + ")";
  }
  return "?";
}

}  // namespace dpiflow::surface
