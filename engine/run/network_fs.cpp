#include "engine/run/network_fs.hpp"

#include <sys/vfs.h>

#include <filesystem>

namespace dpiflow::run {

std::optional<std::string> network_fs_name(long f_type) {
  switch (static_cast<unsigned long>(f_type) & 0xffffffffUL) {  // the magic numbers of linux/magic.h
    case 0x6969UL:
      return "nfs";
    case 0xFF534D42UL:
      return "cifs";
    case 0xFE534D42UL:
      return "smb2";
    case 0x517BUL:
      return "smb";
    case 0x01021997UL:
      return "9p";
    case 0x0BD00BD0UL:
      return "lustre";
    case 0x47504653UL:
      return "gpfs";
    case 0x19830326UL:
      return "beegfs";
    default:
      return std::nullopt;
  }
}

std::optional<std::string> network_file_system(const std::string& path) {
  std::error_code ec;
  std::filesystem::path p = std::filesystem::absolute(path, ec);
  if (ec) return std::nullopt;
  p = p.parent_path();
  while (!p.empty() && !std::filesystem::exists(p, ec)) p = p.parent_path();  // the store may not exist yet
  struct statfs sb {};
  if (p.empty() || ::statfs(p.c_str(), &sb) != 0) return std::nullopt;
  return network_fs_name(static_cast<long>(sb.f_type));
}

}  // namespace dpiflow::run
