// What every rank of an MPI farm must agree on before any run starts: the same vgdr binary, the
// same scenario file, and a results folder they all see.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace vgdr::scenarios {

// The 64-bit FNV-1a hash of a file's bytes; nothing when it cannot be read.
std::optional<std::uint64_t> file_fingerprint(const std::filesystem::path& file);

struct RankIdentity {
  int rank = 0;
  std::string host;
  std::optional<std::uint64_t> binary;    // fingerprint of the rank's vgdr executable
  std::optional<std::uint64_t> scenario;  // fingerprint of the scenario file as the rank reads it
  bool sees_results_dir = false;          // read rank 0's token file in the results folder
  int slots = 1;                          // runs at once on the rank
};

// The identity of this process for the farm's start-up check.
RankIdentity this_rank_identity(int rank, const std::filesystem::path& vgdr_executable,
                                const std::filesystem::path& scenario_file, bool sees_results_dir, int slots);

// "" when every rank agrees with rank 0 (ranks[0]); else an error that names each rank that differs,
// its host and what differs (binary, scenario file, results folder not visible).
std::string farm_identity_error(const std::vector<RankIdentity>& ranks, const std::filesystem::path& scenario_file,
                                const std::filesystem::path& results_dir);

}  // namespace vgdr::scenarios
