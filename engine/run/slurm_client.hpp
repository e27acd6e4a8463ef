// The Slurm commands the Slurm executor uses (sbatch, squeue, scontrol, sacct, scancel), each with a timeout,
// their output parsed. No Slurm library: the client programs are Slurm's stable interface, and a cluster's
// login node always has them.
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace dpiflow::run {

// How an array element ended, once it left the queue (scontrol while Slurm keeps the record, else sacct).
struct SlurmEnd {
  std::string state;  // COMPLETED, FAILED, TIMEOUT, OUT_OF_MEMORY, NODE_FAIL, CANCELLED, ... or "" unknown
  std::string exit_code;  // "137:0" (status:signal) or ""
  std::string reason;
};

struct SlurmQueueEntry {
  std::string state;     // PENDING, RUNNING, COMPLETING, ...
  std::string job_name;  // the array's --job-name
};

class SlurmClient {
 public:
  double timeout_s = 60;  // per command

  // Does a controller answer (`scontrol ping`)?
  bool available(std::string* why = nullptr) const;
  // The cluster's MaxArraySize (elements are 0 .. MaxArraySize-1); 1001 if it cannot be read.
  int max_array_size() const;
  // sbatch --parsable ARGS SCRIPT; the array's job id, or nullopt with *error.
  std::optional<std::string> sbatch(const std::vector<std::string>& args, const std::string& script,
                                    std::string* error) const;
  // The elements of these arrays still in the queue: "ARRAY_INDEX" -> entry. nullopt if squeue failed.
  std::optional<std::map<std::string, SlurmQueueEntry>> queue(const std::vector<std::string>& arrays) const;
  SlurmEnd end_state(const std::string& element) const;
  void cancel(const std::vector<std::string>& ids) const;
};

// "4711_3" -> {"4711", "3"}; nullopt if it is not an array element id.
std::optional<std::pair<std::string, std::string>> split_element_id(const std::string& id);
// Parse `scontrol show job -o` output (key=value words) into a map.
std::map<std::string, std::string> parse_scontrol_line(const std::string& line);

}  // namespace dpiflow::run
