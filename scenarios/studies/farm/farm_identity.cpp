#include "scenarios/studies/farm/farm_identity.h"

#include "scenarios/studies/farm/run_farm.h"
#include "scenarios/schema/fingerprint.h"

#include <array>
#include <fstream>
#include <string_view>

namespace vgdr::scenarios {
namespace fs = std::filesystem;

std::optional<std::uint64_t> file_fingerprint(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return std::nullopt;
  std::uint64_t h = kFnv1aOffsetBasis;
  std::array<char, 1 << 16> buf;
  while (in) {
    in.read(buf.data(), buf.size());
    h = fnv1a_update(h, std::string_view(buf.data(), static_cast<std::size_t>(in.gcount())));
  }
  return h;
}

RankIdentity this_rank_identity(int rank, const fs::path& exe, const fs::path& scenario, bool sees, int slots) {
  return {rank, farm_host_name(), file_fingerprint(exe), file_fingerprint(scenario), sees, slots};
}

std::string farm_identity_error(const std::vector<RankIdentity>& ranks, const fs::path& scenario,
                                const fs::path& results_dir) {
  if (ranks.empty()) return {};
  const RankIdentity& ref = ranks.front();
  std::string err;
  for (const RankIdentity& r : ranks) {
    std::string what;
    auto add = [&](const std::string& s) {
      if (!what.empty()) what.append("; ");
      what.append(s);
    };
    if (!r.binary || r.binary != ref.binary) add("runs a different vgdr binary than rank 0");
    if (!r.scenario) {
      add("cannot read the scenario file " + scenario.string());
    } else if (r.scenario != ref.scenario) {
      add("reads a different scenario file " + scenario.string() + " than rank 0");
    }
    if (r.rank != ref.rank && !r.sees_results_dir)
      add("cannot see the results folder " + results_dir.string() + " (it must be on a file system every rank sees)");
    if (what.empty()) continue;
    if (!err.empty()) err.append("\n");
    err.append("rank ").append(std::to_string(r.rank)).append(" on ").append(r.host).append(": ").append(what);
  }
  if (!err.empty()) err = "the farm's ranks disagree; no run was started:\n" + err;
  return err;
}

}  // namespace vgdr::scenarios
