// Is a path on a network file system (where SQLite's file locking cannot be trusted)?
#pragma once
#include <optional>
#include <string>

namespace dpiflow::run {

// The file system's name ("nfs", "cifs", "lustre", ...) if the directory that holds `path` (or would hold
// it) is on a network file system; nullopt on a local one or when it cannot be told.
std::optional<std::string> network_file_system(const std::string& path);
// The same from a statfs f_type (tests).
std::optional<std::string> network_fs_name(long f_type);

}  // namespace dpiflow::run
