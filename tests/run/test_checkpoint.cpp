// Owns: tests of the checkpoint format (round trip, every refusal, old formats, the observers' states inside),
// bitwise resume at every phase for every kernel and 1-2 threads, SIGTERM/SIGKILL crash safety, and a full disk leaving the old checkpoint whole.
// Not here: the bad-input table of the CLI (test_bad_input.cpp), physics guards (test_guards.cpp).
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "run/checkpoint.hpp"
#include "kernels/contact_kernel.hpp"
#include "core/io.hpp"
#include "cli/default_observers.hpp"
#include "run/run_driver.hpp"
#include "run/snapshot.hpp"
#include "sim/state_hash.hpp"
#include "support/run_outputs.hpp"
#include "support/small_silo.hpp"
#include "support/test_support.hpp"
#include "support/vtp_reader.hpp"

namespace dem {
namespace {

namespace fs = std::filesystem;

using test::kSmallSilo;
using test::small_silo;

fs::path write_config(const fs::path& dir, const std::string& text) {
  fs::create_directories(dir);
  const fs::path f = dir / "config.in.toml";
  std::ofstream(f) << text;
  return f;
}

using test::deterministic_part;
using test::expect_same_outputs;
using test::read_json;

using test::run_quiet;

TEST(Checkpoint, EncodeDecodeRoundTripKeepsEveryByte) {
  const SimConfig cfg = small_silo();
  Simulation sim(cfg);
  for (int k = 0; k < 300; ++k) sim.step();
  CheckpointData c = capture_checkpoint(sim);
  c.progress.phase_steps = 300;
  c.progress.domain_top = 12.5;
  c.observer_states = {"abc", std::string("\0\x01\xff", 3)};
  const std::string bytes = encode_checkpoint(c);
  const CheckpointData d = decode_checkpoint(bytes, "mem");
  EXPECT_EQ(encode_checkpoint(d), bytes);
  EXPECT_EQ(d.step, 300);
  EXPECT_EQ(d.rng, sim.rng().state());
  EXPECT_EQ(d.observer_states, c.observer_states);
  EXPECT_EQ(state_hash(d.particles), state_hash(sim.particles()));
  EXPECT_EQ(std::memcmp(d.particles.fx_old.data(), sim.particles().fx_old.data(), sim.particles().size() * 8), 0);
  EXPECT_EQ(config_hash(cfg), d.config_hash);
}

// What decode_checkpoint refuses `bytes` with, or "(accepted)".
std::string refusal_of(const std::string& bytes) {
  try {
    decode_checkpoint(bytes, "ck.bin");
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "(accepted)";
}

class CheckpointRefusal : public ::testing::Test {
 protected:
  void SetUp() override {
    Simulation sim(small_silo());
    for (int k = 0; k < 10; ++k) sim.step();
    good_ = encode_checkpoint(capture_checkpoint(sim));
  }
  static std::string refusal(const std::string& bytes) { return refusal_of(bytes); }
  static void fix_checksum(std::string& b) {
    const uint64_t sum = fnv1a64(std::string_view(b).substr(0, b.size() - kCheckpointTrailerBytes));
    std::memcpy(b.data() + b.size() - kCheckpointTrailerBytes, &sum, kCheckpointTrailerBytes);
  }
  std::string good_;
};

TEST_F(CheckpointRefusal, TruncatedAtAnyLength) {
  for (std::size_t len : {std::size_t{0}, std::size_t{5}, std::size_t{8}, std::size_t{23}, std::size_t{24},
                          std::size_t{100}, good_.size() / 2, good_.size() - 1}) {
    const std::string msg = refusal(good_.substr(0, len));
    EXPECT_NE(msg, "(accepted)") << len;
    EXPECT_NE(msg.find("ck.bin"), std::string::npos) << msg;
    if (len >= kCheckpointHeaderBytes) EXPECT_NE(msg.find("truncated"), std::string::npos) << len << ": " << msg;
  }
}

// The checkpoint file `b` with its header's format version set to `version` (through the header's walk).
std::string with_version(std::string b, uint32_t version) {
  CheckpointHeader h;
  load_state_bytes(h, std::string_view(b).substr(0, kCheckpointHeaderBytes), "mem", "header");
  h.version = version;
  b.replace(0, kCheckpointHeaderBytes, state_bytes(h));
  return b;
}

TEST_F(CheckpointRefusal, OtherVersionBadChecksumBadMagicTrailingBytes) {
  const uint32_t other = kCheckpointFormatVersion + 1;
  const std::string v = with_version(good_, other);
  EXPECT_NE(refusal(v).find("format version " + std::to_string(other)), std::string::npos) << refusal(v);
  std::string flipped = good_;
  flipped[good_.size() / 2] ^= 0x40;
  EXPECT_NE(refusal(flipped).find("checksum mismatch"), std::string::npos);
  std::string magic = good_;
  magic[0] = 'X';
  EXPECT_NE(refusal(magic).find("not a silodem checkpoint"), std::string::npos);
  EXPECT_NE(refusal(good_ + "xx").find("trailing bytes"), std::string::npos);
  EXPECT_EQ(refusal(good_), "(accepted)");
}

TEST_F(CheckpointRefusal, ConsistentChecksumButBrokenFieldsAreCaught) {
  // Ids must be a permutation (state_hash indexes by id): duplicate one id, fix the checksum.
  CheckpointData c = decode_checkpoint(good_, "x");
  c.particles.id[1] = c.particles.id[0];
  EXPECT_NE(refusal(encode_checkpoint(c)).find("permutation"), std::string::npos);
  c = decode_checkpoint(good_, "x");
  c.particles.radius.pop_back();  // one array shorter than the others
  EXPECT_NE(refusal(encode_checkpoint(c)).find("entries, expected"), std::string::npos);
  c = decode_checkpoint(good_, "x");
  c.config_hash ^= 1;
  EXPECT_NE(refusal(encode_checkpoint(c)).find("config hash"), std::string::npos);
  // A length field pointing past the end with a valid checksum: the reader must not over-read.
  std::string b = good_;
  const uint64_t huge = ~uint64_t{0} / 2;
  std::memcpy(b.data() + kCheckpointHeaderBytes, &huge, 8);  // config text length
  fix_checksum(b);
  EXPECT_NE(refusal(b).find("length exceeds the file"), std::string::npos) << refusal(b);
}

// Format 4 replaced the observers' own blobs, format 5 gave each contact a rolling displacement: a checkpoint
// of format 2, 3 or 4 (an older silodem) is refused, naming the file and both versions, by the decoder and by
// `silodem run --resume` (exit 2, nothing written).
TEST_F(CheckpointRefusal, Format2And3CheckpointsAreRefusedNamingTheFileAndBothVersions) {
  ASSERT_EQ(kCheckpointFormatVersion, 5u);
  for (uint32_t old : {2u, 3u, 4u}) {
    const std::string msg = refusal(with_version(good_, old));
    EXPECT_NE(msg.find("ck.bin: checkpoint format version " + std::to_string(old) +
                       ", this silodem reads version 5 only (written by an older silodem)"),
              std::string::npos)
        << msg;
  }
  const fs::path dir = test::fresh_dir("format3");
  fs::create_directories(dir);
  write_file_atomic(dir / kCheckpointFileName, with_version(good_, 3));
  const auto r = test::run_silodem("run --resume " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((dir / kCheckpointFileName).string() + ": checkpoint format version 3, this silodem reads "
                          "version 5 only"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "config.toml")) << "a refused resume writes nothing";
  fs::remove_all(dir);
}

// The header is written in one place: encode_checkpoint is checkpoint_file_bytes around the payload's walk.
TEST_F(CheckpointRefusal, TheFileIsTheHeaderThePayloadAndTheChecksum) {
  EXPECT_EQ(checkpoint_file_bytes("").size(), kCheckpointHeaderBytes + kCheckpointTrailerBytes);
  const CheckpointData c = decode_checkpoint(good_, "x");
  EXPECT_EQ(checkpoint_file_bytes(state_bytes(c)), good_);
  EXPECT_EQ(good_.substr(0, kCheckpointMagic.size()), kCheckpointMagic);
}

// A checkpoint of the recorded phase holds the observers' states (the analysis observer's sums, the snapshot
// observer's frames); made once for the tests below: the small silo stopped half way through its recording.
class ObserverStateInCheckpoint : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = new fs::path(test::fresh_dir("observer_state"));
    cfg_ = new SimConfig(small_silo());
    cfg_->output_snapshot_every = 4000;
    const nlohmann::json full = run_quiet(*cfg_, *base_ / "full");
    const int64_t fill = full["fill_steps"].get<int64_t>();
    EXPECT_THROW(run_quiet(*cfg_, *base_ / "stopped", nullptr, fill + cfg_->run_transient_steps + cfg_->run_steps / 2),
                 Interrupted);
    good_ = new std::string(read_file(*base_ / "stopped" / kCheckpointFileName));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*base_);
    delete base_;
    delete cfg_;
    delete good_;
  }
  // A resumable copy of the stopped run whose checkpoint has observer state k changed by `edit` (the
  // checksum is valid: only the observer's own walk can refuse it).
  template <class Edit>
  static fs::path edited_run(const std::string& name, std::size_t k, Edit edit) {
    const fs::path dir = *base_ / name;
    fs::remove_all(dir);
    fs::copy(*base_ / "stopped", dir, fs::copy_options::recursive);
    CheckpointData c = decode_checkpoint(*good_, "x");
    edit(c.observer_states.at(k));
    write_checkpoint(dir / kCheckpointFileName, c);
    return dir;
  }
  // What resuming `dir` in process refuses with (the one error type), or "(accepted)".
  static std::string resume_refusal(const fs::path& dir) {
    const CheckpointData c = read_checkpoint(dir / kCheckpointFileName);
    try {
      run_quiet(*cfg_, dir, &c);
    } catch (const CheckpointError& e) {
      return e.what();
    }
    return "(accepted)";
  }
  static fs::path* base_;
  static SimConfig* cfg_;
  static std::string* good_;
};
fs::path* ObserverStateInCheckpoint::base_ = nullptr;
SimConfig* ObserverStateInCheckpoint::cfg_ = nullptr;
std::string* ObserverStateInCheckpoint::good_ = nullptr;

TEST_F(ObserverStateInCheckpoint, HoldsBothObserversAndResumesFromThem) {
  const CheckpointData c = decode_checkpoint(*good_, "x");
  ASSERT_EQ(c.progress.phase, RunPhase::kRecorded);
  ASSERT_EQ(c.observer_states.size(), 2u);  // analysis, snapshots (default_observers' order)
  const auto observers = default_observers(*cfg_);
  EXPECT_NO_THROW(load_observer_states(c, observers));
  CheckpointData again;
  save_observer_states(again, observers);
  EXPECT_EQ(again.observer_states, c.observer_states) << "a loaded state saves to the same bytes";
  const fs::path dir = edited_run("unchanged", 0, [](std::string&) {});
  EXPECT_EQ(resume_refusal(dir), "(accepted)");
  EXPECT_EQ(read_json(dir / "summary.json")["state_hash"], read_json(*base_ / "full" / "summary.json")["state_hash"]);
}

// Truncated or corrupted observer states inside a checkpoint whose checksum is valid: each is a CheckpointError
// naming the checkpoint file and the observer's state, before anything is written.
TEST_F(ObserverStateInCheckpoint, TruncatedOrCorruptedStateIsACheckpointErrorNamingTheFile) {
  // Where the analysis state's walk puts the grid's column and row counts: after the started flag (1 byte),
  // start step and sampling seconds (8 each), then bin width (8), first column (4) | first row (4).
  constexpr std::size_t kColumnsAt = 1 + 8 + 8 + 8 + 4, kRowsAt = kColumnsAt + 4 + 4;
  // The snapshot state's frame count: after start step, open step and next snapshot (8 each).
  constexpr std::size_t kFrameCountAt = 24;
  struct Case {
    const char* name;
    std::size_t observer;
    std::function<void(std::string&)> edit;
    const char* says;
  };
  const Case cases[] = {
      {"analysis_truncated", 0, [](std::string& s) { s.resize(s.size() - 8); },
       "analysis observer state: bin sums count exceeds the file"},  // refused before allocating
      {"analysis_empty", 0, [](std::string& s) { s.clear(); }, "analysis observer state: ends inside recording started"},
      {"analysis_flag", 0, [](std::string& s) { s[0] = 7; }, "recording started is 7, neither 0 nor 1"},
      {"analysis_grid", 0, [](std::string& s) { const int32_t nx = 1 << 30; std::memcpy(s.data() + kColumnsAt, &nx, 4); },
       "analysis observer state: implausible grid"},
      {"analysis_rows", 0, [](std::string& s) { int32_t ny; std::memcpy(&ny, s.data() + kRowsAt, 4); ++ny;
                                                  std::memcpy(s.data() + kRowsAt, &ny, 4); },
       "analysis observer state: bin sums count exceeds the file"},
      {"analysis_trailing", 0, [](std::string& s) { s += "xy"; }, "analysis observer state: unread bytes"},
      {"snapshot_truncated", 1, [](std::string& s) { s.resize(s.size() - 1); },
       "snapshot observer state: frame count exceeds the file"},
      {"snapshot_frames", 1, [](std::string& s) { const uint64_t n = 1u << 30; std::memcpy(s.data() + kFrameCountAt, &n, 8); },
       "snapshot observer state: frame count exceeds the file"},
  };
  for (const Case& k : cases) {
    const fs::path dir = edited_run(k.name, k.observer, k.edit);
    const std::string file = (dir / kCheckpointFileName).string();
    const std::string msg = resume_refusal(dir);
    EXPECT_NE(msg.find(file + ": corrupt checkpoint: "), std::string::npos) << k.name << ": " << msg;
    EXPECT_NE(msg.find(k.says), std::string::npos) << k.name << ": " << msg;
    EXPECT_FALSE(fs::exists(dir / "summary.json")) << k.name;
  }
}

// The same through the command line: exit status 2 (bad input, as any bad checkpoint), the file named.
TEST_F(ObserverStateInCheckpoint, CliResumeOfACorruptObserverStateExitsTwoNamingTheFile) {
  const fs::path dir = edited_run("cli_truncated", 0, [](std::string& s) { s.resize(s.size() / 2); });
  const auto r = test::run_silodem("run --resume " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((dir / kCheckpointFileName).string() + ": corrupt checkpoint: analysis observer state"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

// The fuzz seeds (tests/fuzz/make_corpus_checkpoint.sh) are checkpoints of this format: the fill one decodes,
// its payload seed decodes once wrapped as the fuzz target wraps it, and the recorded one carries both observers'
// states, which load (so the fuzz target's mutations start inside the observers' parsers); the clogged one holds
// tangential springs and an open clog record (so they start inside those lists too).
TEST(FuzzCorpus, SeedsAreCheckpointsOfTheCurrentFormat) {
  const fs::path dir = test::source_path("tests/fuzz/corpus_checkpoint");
  const CheckpointData fill = read_checkpoint(dir / "n3_fill.bin");
  EXPECT_EQ(fill.progress.phase, RunPhase::kFill);
  const std::string payload = read_file(dir / "n3_fill_payload.bin");
  ASSERT_FALSE(payload.empty());
  EXPECT_EQ(payload[0] & 1, 1) << "the payload seed's first byte must be odd";
  EXPECT_EQ(encode_checkpoint(decode_checkpoint(checkpoint_file_bytes(std::string_view(payload).substr(1)), "p")),
            read_file(dir / "n3_fill.bin"));
  const CheckpointData rec = read_checkpoint(dir / "n3_recorded.bin");
  ASSERT_EQ(rec.progress.phase, RunPhase::kRecorded);
  const SimConfig cfg = parse_config(rec.config_toml, "n3_recorded.bin");
  const auto observers = default_observers(cfg);
  ASSERT_EQ(observers.size(), 2u) << "the analysis and the snapshot observer";
  EXPECT_NO_THROW(load_observer_states(rec, observers));
  EXPECT_NE(refusal_of(read_file(dir / "truncated.bin")).find("truncated"), std::string::npos);
  const CheckpointData clogged = read_checkpoint(dir / "n150_clogged.bin");
  EXPECT_TRUE(clogged.progress.clog.clogged()) << "the seed must hold an open clog";
  EXPECT_FALSE(clogged.contact_history.pairs.empty()) << "and the springs of its contacts";
}

TEST(Checkpoint, OtherConfigIsRefusedNamingTheKeys) {
  SimConfig cfg = small_silo();
  Simulation sim(cfg);
  const CheckpointData c = capture_checkpoint(sim);
  EXPECT_NO_THROW(check_checkpoint_config(c, cfg, "ck"));
  SimConfig other = cfg;
  other.run_steps += 1;
  other.contact_mu_p = 0.3;
  try {
    check_checkpoint_config(c, other, "ck");
    FAIL() << "accepted a checkpoint of another config";
  } catch (const CheckpointError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("different config"), std::string::npos) << m;
    EXPECT_NE(m.find("run.steps (checkpoint 20000, now 20001)"), std::string::npos) << m;
    EXPECT_NE(m.find("contact.mu_p"), std::string::npos) << m;
  }
}

// The bitwise check: stop in the fill, in the transient and in the recorded phase, resume each time
// (a chain of three resumes), and compare every output with an uninterrupted run; every kernel this CPU
// runs, at 1 and 2 threads.
struct KernelThreads {
  std::string kernel;
  int threads;
};

class BitwiseResume : public ::testing::TestWithParam<KernelThreads> {};

TEST_P(BitwiseResume, ChainOfResumesEqualsUninterruptedRun) {
  const auto [kernel, threads] = GetParam();
  const KernelInfo& k = test::kernel_named(kernel);
  if (!kernel_supported(k)) GTEST_SKIP() << kernel << " needs an ISA this CPU lacks";
  SimConfig cfg = small_silo(kernel, threads);
  cfg.output_snapshot_every = 4000;  // 5 frames, written as taken: the resumed ones must be byte-identical
  const fs::path base = test::fresh_dir("bitwise_" + kernel + std::to_string(threads));
  const nlohmann::json full = run_quiet(cfg, base / "full");
  EXPECT_EQ(full["resumes"], nlohmann::json::array()) << "an uninterrupted run resumed from nothing";
  EXPECT_EQ(full["snapshots"], 5);
  ASSERT_GT(full["exits_recorded"].get<int64_t>(), 0) << "the test silo must drain while recording";
  const int64_t fill = full["fill_steps"].get<int64_t>();
  const int64_t stops[] = {fill / 2, fill + cfg.run_transient_steps / 2,
                           fill + cfg.run_transient_steps + cfg.run_steps / 2};
  const fs::path dir = base / "resumed";
  EXPECT_THROW(run_quiet(cfg, dir, nullptr, stops[0]), Interrupted);
  const char* phases[] = {"fill", "transient", "recorded"};
  std::vector<int64_t> resumed_at;
  for (int s = 0; s < 3; ++s) {
    const CheckpointData c = read_checkpoint(dir / kCheckpointFileName);
    resumed_at.push_back(c.step);
    EXPECT_STREQ(phase_name(c.progress.phase), phases[s]);
    EXPECT_GE(c.step, stops[s]);
    EXPECT_EQ(c.step % kCheckpointGridSteps, 0);
    if (s < 2) EXPECT_THROW(run_quiet(cfg, dir, &c, stops[s + 1]), Interrupted);
    else run_quiet(cfg, dir, &c);
  }
  const nlohmann::json resumed = read_json(dir / "summary.json");
  EXPECT_EQ(resumed["resumes"], nlohmann::json(resumed_at)) << "the steps it resumed from, in order";
  EXPECT_EQ(resumed["state_hash"], full["state_hash"]);
  EXPECT_EQ(resumed["neighbor_builds"], full["neighbor_builds"]);
  EXPECT_FALSE(fs::exists(dir / kCheckpointFileName)) << "a finished run keeps no checkpoint";
  expect_same_outputs(base / "full", dir);
  fs::remove_all(base);
}

std::vector<KernelThreads> kernel_thread_cases() {
  std::vector<KernelThreads> out;
  for (const KernelInfo& k : available_kernels())
    for (int t : {1, 2}) out.push_back({std::string(k.name), t});
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllKernels, BitwiseResume, ::testing::ValuesIn(kernel_thread_cases()),
                         [](const auto& info) { return info.param.kernel + "_t" + std::to_string(info.param.threads); });

// --- the CLI: signals, SIGKILL, full disk ---

// Starts silodem with args (stdout+stderr to log); returns its pid.
pid_t spawn_silodem(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    std::string bin = SILODEM_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(bin.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_status(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

int elapsed_ms(std::chrono::steady_clock::time_point t0) {
  return static_cast<int>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() - t0).count());
}

std::string summary_hash(const fs::path& dir) { return read_json(dir / "summary.json")["state_hash"]; }

// Every file a reader can see in the run dir is whole: the checkpoint decodes, JSON parses.
void expect_no_torn_files(const fs::path& dir) {
  if (!fs::exists(dir)) return;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find(".tmp.") != std::string::npos) continue;  // never read by anyone; removed on resume
    if (name == kCheckpointFileName) EXPECT_NO_THROW(read_checkpoint(e.path())) << "torn checkpoint";
    if (name == "summary.json") EXPECT_NO_THROW(read_json(e.path())) << "torn summary.json";
    if (name == "config.toml") EXPECT_NO_THROW(load_config(e.path().string())) << "torn config.toml";
  }
}

class CliCrashSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = test::fresh_dir("crash");
    config_ = write_config(base_, std::string(kSmallSilo) + "checkpoint_every = 2000\n").string();
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = test::run_silodem("run " + config_ + " --out " + (base_ / "full").string());
    whole_ms_ = elapsed_ms(t0);
    ASSERT_EQ(r.status, 0) << r.output;
    reference_ = summary_hash(base_ / "full");
  }
  void TearDown() override { fs::remove_all(base_); }
  fs::path base_;
  std::string config_, reference_;
  int whole_ms_ = 0;  // how long the uninterrupted run took
};

TEST_F(CliCrashSafety, SigtermWritesACheckpointAndExitsThenResumeIsBitwise) {
  const fs::path dir = base_ / "term";
  const pid_t pid = spawn_silodem({"run", config_, "--out", dir.string()}, base_ / "term.log");
  // Wait for the first periodic checkpoint, so the signal arrives mid-run.
  for (int k = 0; k < 20000 && !fs::exists(dir / kCheckpointFileName); ++k)  // up to ~20 s (ASan, loaded CI)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(pid, SIGTERM);
  const int status = wait_status(pid);
  const std::string log = read_file(base_ / "term.log");
  if (status == 0) GTEST_SKIP() << "the run finished before the signal arrived";
  EXPECT_EQ(status, 128 + SIGTERM) << log;
  EXPECT_NE(log.find("SIGTERM: stopped at step"), std::string::npos) << log;
  EXPECT_NE(log.find("silodem run --resume"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  expect_no_torn_files(dir);
  const auto r = test::run_silodem("run --resume " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(summary_hash(dir), reference_);
}

// SIGKILLs dir's run (config, or its checkpoint once there is one) at random moments (seeded: reproducible), up to
// 0.8 of `whole_ms` (how long the uninterrupted run took: so most land, on a fast or a loaded machine), resuming
// each time, until it completes. Returns how many SIGKILLs landed; fails if a run exits otherwise.
int kill_and_resume_until_done(const std::string& config, const fs::path& dir, const fs::path& log, unsigned seed,
                               int whole_ms) {
  std::mt19937 gen(seed);
  std::uniform_int_distribution<int> delay_ms(std::max(1, whole_ms / 20), std::max(2, whole_ms * 4 / 5));
  int kills = 0, attempts = 0;
  bool done = false;
  constexpr int kKills = 4, kMaxAttempts = 30;
  while (!done && attempts++ < kMaxAttempts) {
    std::vector<std::string> args = fs::exists(dir / kCheckpointFileName)
                                        ? std::vector<std::string>{"run", "--resume", dir.string()}
                                        : std::vector<std::string>{"run", config, "--out", dir.string()};
    const pid_t pid = spawn_silodem(args, log);
    if (kills < kKills) {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(gen)));
      ::kill(pid, SIGKILL);  // counted below only if it landed before the run finished
    }
    const int status = wait_status(pid);
    expect_no_torn_files(dir);
    if (status == 0) {
      done = true;
    } else if (status == 128 + SIGKILL) {
      ++kills;
    } else {
      ADD_FAILURE() << "exit status " << status << ": " << read_file(log);
      break;
    }
  }
  EXPECT_TRUE(done) << "the run never completed";
  return kills;
}

// The unit-test share of the kill loop (tests/run/kill_loop.sh runs many more): SIGKILL at random moments,
// resume from whatever checkpoint is there (or start over), until the run completes.
TEST_F(CliCrashSafety, RandomSigkillsThenResumeGiveTheUninterruptedHash) {
  const fs::path dir = base_ / "kill";
  const int kills = kill_and_resume_until_done(config_, dir, base_ / "kill.log", 12345, whole_ms_);
  EXPECT_GE(kills, 1);
  EXPECT_EQ(summary_hash(dir), reference_) << "after " << kills << " SIGKILLs";
}

// The kill test with the tangential spring (k_t = 2/7 k_n) on the fast tier, whose shear displacements live by
// list entry inside the kernel's pipeline: each resume restores them from the checkpoint (by grain ids) onto a
// fresh list, and the run ends bitwise the uninterrupted one. avx2_fast runs on every x86-64 CPU with AVX2;
// avx512_fast is skipped where AVX-512 is missing.
class FastSpringKill : public ::testing::TestWithParam<std::string> {};

TEST_P(FastSpringKill, RandomSigkillsThenResumeGiveTheUninterruptedHash) {
  const std::string kernel = GetParam();
  if (!kernel_supported(test::kernel_named(kernel))) GTEST_SKIP() << kernel << " needs an ISA this CPU lacks";
  const fs::path base = test::fresh_dir("kill_fast_spring_" + kernel);
  std::string text = kSmallSilo;
  const std::string from = "kernel = \"scalar\"";
  text.replace(text.find(from), from.size(), "kernel = \"" + kernel + "\"");
  char k_t[64];
  std::snprintf(k_t, sizeof k_t, "%.17g", 2.0 / 7.0 * SimConfig{}.contact_k_n);
  const std::string config =
      write_config(base, text + "checkpoint_every = 2000\n[contact]\nk_t = " + k_t + "\n").string();
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = test::run_silodem("run " + config + " --out " + (base / "full").string());
  const int whole_ms = elapsed_ms(t0);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json full = read_json(base / "full" / "summary.json");
  ASSERT_EQ(full["kernel"], kernel) << "the run must be on the kernel under test";
  ASSERT_GT(full["exits_recorded"].get<int64_t>(), 0) << "the test silo must drain while recording";
  const fs::path dir = base / "kill";
  const int kills = kill_and_resume_until_done(config, dir, base / "kill.log", 2718, whole_ms);
  EXPECT_GE(kills, 1);
  EXPECT_EQ(summary_hash(dir), full["state_hash"].get<std::string>()) << "after " << kills << " SIGKILLs";
  fs::remove_all(base);
}

INSTANTIATE_TEST_SUITE_P(WithSpring, FastSpringKill, ::testing::Values("avx2_fast", "avx512_fast"),
                         [](const auto& info) { return info.param; });

// The reproduction: silo_tiny with a frame every 2000 steps, stopped half way through the recording
// and resumed: the same snapshots.pvd, binary .vtp frames and walls.vtp, byte for byte, named after the step
// each was taken at; the first frame's appended data is the state of that step.
TEST(SnapshotResume, StoppedAndResumedRunWritesTheSameFramesAsAnUninterruptedOne) {
  const fs::path base = test::fresh_dir("snapshot_resume");
  const std::string run = "run " + test::source_path("configs/silo_tiny.toml") + " --set output.snapshot_every=2000";
  auto r = test::run_silodem(run + " --out " + (base / "full").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json full = read_json(base / "full" / "summary.json");
  const int64_t rec0 = full["fill_steps"].get<int64_t>() + full["transient_steps"].get<int64_t>();
  const int64_t half = rec0 + full["steps"].get<int64_t>() / 2;
  r = test::run_silodem(run + " --out " + (base / "resumed").string() + " --stop-at-step " + std::to_string(half));
  ASSERT_EQ(r.status, 3) << r.output;
  EXPECT_TRUE(fs::exists(base / "resumed" / "snapshots")) << "frames before the stop are on disk already";
  r = test::run_silodem("run --resume " + (base / "resumed").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string pvd = read_file(base / "full" / "snapshots.pvd");
  EXPECT_EQ(read_file(base / "resumed" / "snapshots.pvd"), pvd);
  // The first frame: the first sample at 2000 recorded steps, named after its step, timed from the opening.
  const int64_t first = rec0 + 2000 + (50 - (rec0 + 2000) % 50) % 50;  // analysis.sample_every = 50
  EXPECT_NE(pvd.find(snapshot_frame_name(first)), std::string::npos) << pvd;
  std::size_t frames = 0;
  for (const auto& e : fs::directory_iterator(base / "full" / "snapshots")) {
    ++frames;
    EXPECT_EQ(read_file(e.path()), read_file(base / "resumed" / "snapshots" / e.path().filename())) << e.path();
  }
  EXPECT_EQ(frames, 5u);
  EXPECT_EQ(full["snapshots"], 5);
  // The first frame's binary content is the run's state: 400 grains in id order, the step it is named after,
  // its time since the opening as in the .pvd, radii in [d_min/2, d_max/2] = [0.45, 0.55].
  const test::VtpFile frame = test::parse_vtp(read_file(base / "full" / "snapshots" / snapshot_frame_name(first)));
  EXPECT_EQ(frame.piece("NumberOfPoints"), 400);
  EXPECT_EQ(frame.values<int64_t>("step", "Int64"), std::vector<int64_t>{first});
  const double t = frame.values<double>("TimeValue", "Float64").at(0);
  EXPECT_DOUBLE_EQ(t, static_cast<double>(first - full["fill_steps"].get<int64_t>()) * SimConfig{}.time_dt);
  const auto id = frame.values<int32_t>("id", "Int32");
  ASSERT_EQ(id.size(), 400u);
  for (int32_t k = 0; k < 400; ++k) EXPECT_EQ(id[k], k);
  double y_max = -1e300;
  const auto radii = frame.values<double>("radius [d]", "Float64");
  const auto xyz = frame.values<double>("Points", "Float64");
  for (const double ri : radii) EXPECT_TRUE(ri >= 0.45 && ri <= 0.55) << ri;
  for (std::size_t k = 0; k < 400; ++k) y_max = std::max(y_max, xyz.at(3 * k + 1));
  // walls.vtp: written once, the same bytes after the resume; W = 20, D = 8 (silo_tiny), above every grain.
  const std::string walls = read_file(base / "full" / kWallsFileName);
  EXPECT_EQ(read_file(base / "resumed" / kWallsFileName), walls);
  const test::VtpFile w = test::parse_vtp(walls);
  EXPECT_EQ(w.values<double>("width [d]", "Float64"), std::vector<double>{20.0});
  EXPECT_EQ(w.values<double>("orifice_width [d]", "Float64"), std::vector<double>{8.0});
  EXPECT_GT(w.values<double>("Points", "Float64").at(1), y_max);
  EXPECT_EQ(read_json(base / "resumed" / "summary.json")["resumes"], nlohmann::json::array({half}));
  fs::remove_all(base);
}

TEST_F(CliCrashSafety, StopAtStepThenResumeWithTheConfigGiven) {
  const fs::path dir = base_ / "stop";
  auto r = test::run_silodem("run " + config_ + " --out " + dir.string() + " --stop-at-step 30000");
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("stopped at step 30000"), std::string::npos) << r.output;
  r = test::run_silodem("run " + config_ + " --resume " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(summary_hash(dir), reference_);
  EXPECT_FALSE(fs::exists(dir / kCheckpointFileName)) << "a finished run keeps no checkpoint";
}

// A full disk (here: the file-size limit, EFBIG) while writing a checkpoint: OutputError naming the file,
// and the previous checkpoint is still there, whole.
TEST(CheckpointDiskFull, FailedWriteLeavesThePreviousCheckpointIntact) {
  const fs::path dir = test::fresh_dir("diskfull");
  fs::create_directories(dir);
  Simulation sim(small_silo());
  for (int k = 0; k < 5; ++k) sim.step();
  const CheckpointData first = capture_checkpoint(sim);
  const fs::path file = dir / kCheckpointFileName;
  write_checkpoint(file, first);
  const std::string before = read_file(file);
  for (int k = 0; k < 5; ++k) sim.step();
  rlimit old{};
  ::getrlimit(RLIMIT_FSIZE, &old);
  struct sigaction ign{}, prev{};
  ign.sa_handler = SIG_IGN;
  ::sigaction(SIGXFSZ, &ign, &prev);
  rlimit small = old;
  small.rlim_cur = 4096;  // [bytes] far below a checkpoint of 200 grains (~30 kB)
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_checkpoint(file, capture_checkpoint(sim));
  } catch (const OutputError& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::sigaction(SIGXFSZ, &prev, nullptr);
  EXPECT_NE(message.find(file.string()), std::string::npos) << message;
  EXPECT_EQ(read_file(file), before);
  EXPECT_EQ(read_checkpoint(file).step, 5);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename(), kCheckpointFileName) << "left behind: " << e.path();
  fs::remove_all(dir);
}

TEST(CheckpointDiskFull, CliReportsTheFullDiskWithExitStatus1) {
  const fs::path dir = test::fresh_dir("diskfull_cli");
  const fs::path cfg = write_config(dir, std::string(kSmallSilo) + "checkpoint_every = 2000\n");
  // ulimit -f counts 1024-byte blocks: config.toml fits, the checkpoint does not.
  const std::string cmd = "bash -c 'ulimit -f 8; exec " + std::string(SILODEM_BINARY) + " run " + cfg.string() +
                          " --out " + (dir / "out").string() + "' 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int rc = ::pclose(pipe);
  EXPECT_EQ(WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, 1) << out;
  EXPECT_NE(out.find("checkpoint.bin: cannot write"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "out" / kCheckpointFileName));
  fs::remove_all(dir);
}

TEST(CheckpointDiskFull, UnwritableOutputDirectoryIsExitStatus1) {
  // /proc refuses new directories even for root, where permission bits would not.
  const auto r = test::run_silodem("run " + test::source_path("configs/silo_tiny.toml") + " --out /proc/silodem_no");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("/proc/silodem_no"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace dem
