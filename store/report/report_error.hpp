// A report that cannot be made (no store, unknown campaign, unwritable output folder); what() says which.
#pragma once
#include <stdexcept>

namespace dpiflow::store::report {

class ReportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace dpiflow::store::report
