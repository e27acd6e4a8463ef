// The canonical text of a JSON document, the input of every task key (docs/canonical-form.md): object keys
// sorted by bytes, no whitespace, integers in decimal, floats rounded to 15 significant digits and printed
// with "%.15g", strings with the minimal JSON escapes. Written here, not by the JSON library, so keys never
// change with it.
#pragma once
#include <string>

#include "engine/core/json.hpp"

namespace dpiflow::wf {

void append_canonical(const Json& j, std::string& out);
std::string canonical_json(const Json& j);

// Every float rounded with canonical_double (in place), -0 turned into 0.
void canonicalize_numbers(Json& j);

}  // namespace dpiflow::wf
