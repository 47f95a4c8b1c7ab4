#include "scenarios/studies/farm/mpi_farm.h"

#include <mpi.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "scenarios/report/results_dir.h"
#include "scenarios/studies/farm/child_slots.h"
#include "scenarios/studies/farm/farm_identity.h"
#include "scenarios/studies/farm/farm_progress.h"
#include "scenarios/studies/farm/farm_schedule.h"

namespace vgdr::scenarios {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
// Messages between rank 0 and the others. Rank 0 -> rank: kControl ({"finish"} or a batch), kVerdict
// (the start-up check), kAssign (a run) or kNone (no more runs for this slot). Rank -> rank 0:
// kIdentity (the start-up check), kRequest ({run that ended or -1, exit code, signal}: ask for a run).
enum Tag : int { kControl = 1, kIdentity, kVerdict, kRequest, kAssign, kNone };

void send_text(const std::string& s, int dest, int tag) {
  MPI_Send(s.data(), static_cast<int>(s.size()), MPI_CHAR, dest, tag, MPI_COMM_WORLD);
}

// Receives the pending message with `tag` from `source` as text (after a probe said it is there).
std::string recv_text(int source, int tag) {
  MPI_Status st;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &st);
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  std::string s(static_cast<std::size_t>(n), '\0');
  MPI_Recv(s.data(), n, MPI_CHAR, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return s;
}

// Waits, polling with farm_poll_pause, for a message with `tag` from `source`; returns its source, or
// -1 when a termination signal arrived first.
int wait_for(int source, int tag, const TerminationWatch& watch) {
  for (;;) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &st);
    if (flag) return st.MPI_SOURCE;
    if (watch.received()) return -1;
    farm_poll_pause();
  }
}

json run_to_json(std::size_t id, const FarmRun& r) {
  return {{"id", id}, {"name", r.name}, {"args", r.args}, {"log", r.log.string()}, {"cost", r.cost}};
}

json identity_to_json(const RankIdentity& i) {
  return {{"rank", i.rank}, {"host", i.host}, {"binary", i.binary ? json(*i.binary) : json()},
          {"scenario", i.scenario ? json(*i.scenario) : json()}, {"sees", i.sees_results_dir}, {"slots", i.slots}};
}

RankIdentity identity_from_json(const json& j) {
  RankIdentity i{j["rank"], j["host"], std::nullopt, std::nullopt, j["sees"], j["slots"]};
  if (!j["binary"].is_null()) i.binary = j["binary"].get<std::uint64_t>();
  if (!j["scenario"].is_null()) i.scenario = j["scenario"].get<std::uint64_t>();
  return i;
}

// Whether the token file rank 0 wrote into the results folder reads as `token` here.
bool sees_token(const fs::path& file, const std::string& token) {
  std::ifstream in(file);
  std::string s;
  std::getline(in, s);
  return in.good() || in.eof() ? s == token : false;
}
}  // namespace

struct MpiFarm::State {
  fs::path exe;
  int rank = 0, size = 1;
  int ranks_on_node = 1;
  int hosts = 1;
  bool interrupted = false;  // stopped by a signal: the job is being torn down, no goodbye
};

namespace {
int ranks_on_this_node();
}

MpiFarm::MpiFarm(fs::path exe) : state_(std::make_unique<State>()) {
  state_->exe = std::move(exe);
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &state_->rank);
  MPI_Comm_size(MPI_COMM_WORLD, &state_->size);
  state_->ranks_on_node = ranks_on_this_node();  // collective: every rank calls it here
}

MpiFarm::~MpiFarm() {
  if (state_->interrupted) return;  // a rank died or the job was cancelled: MPI may not finish
  if (is_master()) {
    const std::string finish = json{{"finish", true}}.dump();
    for (int r = 1; r < state_->size; ++r) send_text(finish, r, kControl);
  }
  MPI_Finalize();
}

bool MpiFarm::is_master() const { return state_->rank == 0; }
int MpiFarm::rank() const { return state_->rank; }
int MpiFarm::size() const { return state_->size; }

std::string MpiFarm::describe() const {
  return std::to_string(state_->size) + " MPI ranks on " + std::to_string(state_->hosts) + " host" +
         (state_->hosts == 1 ? "" : "s");
}

namespace {
// The cores a rank may use: its CPU affinity, shared out among the ranks of its node when the
// launcher did not bind them (every rank then sees every core).
int cores_of_rank(int ranks_on_node) {
  const int owned = cores_owned();
  const int online = static_cast<int>(::sysconf(_SC_NPROCESSORS_ONLN));
  if (ranks_on_node > 1 && owned >= online) return std::max(1, owned / ranks_on_node);
  return owned;
}

int ranks_on_this_node() {
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int n = 1;
  MPI_Comm_size(node, &n);
  MPI_Comm_free(&node);
  return n;
}

void send_request(std::size_t run_or_none, const FarmRunEnd& end, bool none) {
  const std::array<int, 3> m{none ? -1 : static_cast<int>(run_or_none), end.exit_code, end.signal};
  MPI_Send(m.data(), 3, MPI_INT, 0, kRequest, MPI_COMM_WORLD);
}

// Whether a message with `tag` from rank 0 is waiting.
bool pending_from_master(int tag) {
  int flag = 0;
  MPI_Iprobe(0, tag, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
  return flag != 0;
}

// One batch of runs on a rank other than 0: the start-up check, then runs as rank 0 hands them out,
// `slots` at a time. Returns false when a termination signal stopped it (its runs are killed).
bool serve_batch(const json& batch, int rank, int cores, const fs::path& exe, const TerminationWatch& watch) {
  FarmSettings s;
  s.jobs = batch["jobs"];
  s.threads_per_run = batch["threads_per_run"];
  const int slots = farm_slots(s, cores);
  const bool sees = sees_token(batch["token_file"].get<std::string>(), batch["token"]);
  const fs::path scenario = batch["scenario_file"].get<std::string>();
  send_text(identity_to_json(this_rank_identity(rank, exe, scenario, sees, slots)).dump(), 0, kIdentity);
  if (wait_for(0, kVerdict, watch) < 0) return false;
  if (!json::parse(recv_text(0, kVerdict)).value("ok", false)) return true;  // rank 0 reports why
  ChildSlots children(exe, s.threads_per_run);
  for (int k = 0; k < slots; ++k) send_request(0, {}, true);
  int open = slots, runs_here = 0;
  const std::string host = farm_host_name();
  while (open > 0 || children.running() > 0) {
    for (const auto& [id, end] : children.poll()) send_request(id, end, false);
    while (pending_from_master(kAssign)) {
      const json r = json::parse(recv_text(0, kAssign));
      FarmRun run{r["name"], r["args"].get<std::vector<std::string>>(), r["log"].get<std::string>(), r["cost"]};
      children.start(r["id"].get<std::size_t>(), run, rank);
      ++runs_here;
    }
    while (pending_from_master(kNone)) {
      recv_text(0, kNone);
      --open;
    }
    if (watch.received()) return false;  // ~ChildSlots stops the runs
    if (open > 0 || children.running() > 0) farm_poll_pause();
  }
  if (runs_here == 0) {
    std::cerr << "vgdr: rank " << rank << " on " << host << ": no run left for this rank (" << batch["runs"].get<int>()
              << " runs, " << batch["ranks"].get<int>() << " ranks); it idles until rank 0 ends the command\n";
  }
  return true;
}
}  // namespace

int MpiFarm::serve() {
  const TerminationWatch watch;
  const int cores = cores_of_rank(state_->ranks_on_node);
  for (;;) {
    bool stopped = wait_for(0, kControl, watch) < 0;
    if (!stopped) {
      const json control = json::parse(recv_text(0, kControl));
      if (control.value("finish", false)) return 0;
      stopped = !serve_batch(control, state_->rank, cores, state_->exe, watch);
    }
    if (stopped) {
      state_->interrupted = true;
      return 1;
    }
  }
}

namespace {
// Rank 0's side of the start-up check: every other rank reports its identity for `batch`; the
// verdict goes back to all. Returns the identities (rank 0 first); throws when they disagree.
std::vector<RankIdentity> check_ranks(const json& batch, int size, const RankIdentity& own,
                                      const TerminationWatch& watch) {
  for (int r = 1; r < size; ++r) send_text(batch.dump(), r, kControl);
  std::vector<RankIdentity> ids{own};
  for (int r = 1; r < size; ++r) {
    if (wait_for(r, kIdentity, watch) < 0) end_stopped_farm("the run farm was stopped during its start-up check", nullptr);
    ids.push_back(identity_from_json(json::parse(recv_text(r, kIdentity))));
  }
  const std::string err = farm_identity_error(ids, batch["scenario_file"].get<std::string>(),
                                              fs::path(batch["token_file"].get<std::string>()).parent_path());
  for (int r = 1; r < size; ++r) send_text(json{{"ok", err.empty()}}.dump(), r, kVerdict);
  if (!err.empty()) throw std::runtime_error(err);
  return ids;
}

// The token rank 0 writes into the results folder for the other ranks to read back (a failed write is an
// error naming the file and its cause, not a token the ranks then fail to match).
std::string write_token(const fs::path& file) {
  const std::string token = farm_host_name() + ":" + std::to_string(::getpid()) + ":" +
                            std::to_string(std::chrono::steady_clock::now().time_since_epoch().count());
  write_staged_file(file, [&](std::ostream& out) { out << token << '\n'; });
  return token;
}
}  // namespace

FarmOutcome MpiFarm::run(const std::vector<FarmRun>& runs, const FarmSettings& s) {
  if (!is_master()) throw std::logic_error("MpiFarm::run is rank 0's; the other ranks serve()");
  const TerminationWatch watch;
  const int own_slots = farm_slots(s, cores_of_rank(state_->ranks_on_node));
  const fs::path token_file = s.results_dir / ".farm-token";
  const json batch{{"jobs", s.jobs},           {"threads_per_run", s.threads_per_run},
                   {"scenario_file", s.scenario_file.string()}, {"token_file", token_file.string()},
                   {"token", write_token(token_file)}, {"runs", runs.size()}, {"ranks", state_->size}};
  std::vector<RankIdentity> ids;
  try {
    ids = check_ranks(batch, state_->size, this_rank_identity(0, state_->exe, s.scenario_file, true, own_slots), watch);
  } catch (...) {
    fs::remove(token_file);
    throw;
  }
  fs::remove(token_file);
  std::map<std::string, int> hosts;
  int worker_slots = 0;
  for (const RankIdentity& i : ids) {
    ++hosts[i.host];
    if (i.rank != 0) worker_slots += i.slots;
  }
  state_->hosts = static_cast<int>(hosts.size());
  LongestFirstQueue queue = farm_queue(runs);
  FarmOutcome out{std::vector<FarmRunEnd>(runs.size()), std::vector<int>(runs.size(), -1)};
  std::vector<bool> ended(runs.size(), false);
  FarmProgress progress(runs, s.quiet);
  ChildSlots own(state_->exe, s.threads_per_run);
  std::size_t n_ended = 0;
  int nones = 0;
  auto record = [&](std::size_t i, const FarmRunEnd& end, int rank) {
    out.ends[i] = end;
    ended[i] = true;
    ++n_ended;
    progress.ended(i, end, rank);
  };
  while (n_ended < runs.size() || nones < worker_slots) {
    bool busy = false;
    while (static_cast<int>(own.running()) < own_slots) {
      const auto i = queue.next();
      if (!i) break;
      own.start(*i, runs[*i], 0);
      out.ranks[*i] = 0;
      progress.started(*i, 0);
      busy = true;
    }
    for (const auto& [i, end] : own.poll()) record(i, end, 0);
    for (int flag = 1; flag;) {
      MPI_Status st;
      MPI_Iprobe(MPI_ANY_SOURCE, kRequest, MPI_COMM_WORLD, &flag, &st);
      if (!flag) break;
      std::array<int, 3> m{};
      MPI_Recv(m.data(), 3, MPI_INT, st.MPI_SOURCE, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (m[0] >= 0) record(static_cast<std::size_t>(m[0]), {m[1], m[2]}, st.MPI_SOURCE);
      if (const auto i = queue.next()) {
        send_text(run_to_json(*i, runs[*i]).dump(), st.MPI_SOURCE, kAssign);
        out.ranks[*i] = st.MPI_SOURCE;
        progress.started(*i, st.MPI_SOURCE);
      } else {
        send_text("", st.MPI_SOURCE, kNone);
        ++nones;
      }
      busy = true;
    }
    if (const auto sig = watch.received()) {
      std::vector<std::pair<std::size_t, int>> lost;
      for (std::size_t i = 0; i < runs.size(); ++i)
        if (out.ranks[i] >= 0 && !ended[i]) lost.push_back({i, out.ranks[i]});
      state_->interrupted = true;
      end_stopped_farm(lost_runs_message(runs, lost, *sig), &own);
    }
    if (!busy) farm_poll_pause();
  }
  return out;
}

}  // namespace vgdr::scenarios
