#pragma once
// Helpers for the end-to-end suites: running the evbatch binary as a child process, temporary
// folders, reading output trees, and finding the real meshes (zoo, SMAL).

#include <sys/types.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace evbatch::e2e {

namespace fs = std::filesystem;

// The evbatch binary under test (EVBATCH_BINARY, set by CMake to $<TARGET_FILE:evbatch>).
[[nodiscard]] std::string evbatch_binary();

struct ProcessResult {
  int exit_code = -1;  // when the process exited
  int signal = 0;      // when a signal ended it
  std::string out;     // stdout
  std::string err;     // stderr
};

// Runs evbatch with `args` and waits for it; stdout and stderr go through files (no pipe limits).
// `binary` replaces evbatch_binary() when given (e.g. a copy standing for another build).
[[nodiscard]] ProcessResult run_evbatch(const std::vector<std::string>& args,
                                        const fs::path& scratch, const std::string& binary = "");

// A running evbatch in its own process group (so its extraction children can be killed with it).
class RunningEvbatch {
 public:
  RunningEvbatch(const std::vector<std::string>& args, const fs::path& scratch);
  ~RunningEvbatch();
  RunningEvbatch(const RunningEvbatch&) = delete;
  RunningEvbatch& operator=(const RunningEvbatch&) = delete;

  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] bool exited();  // non-blocking: has it ended (by itself or a signal)?
  void kill_group();            // SIGKILL to the whole process group
  ProcessResult wait();

 private:
  pid_t pid_ = -1;
  bool reaped_ = false;
  int status_ = 0;
  fs::path out_path_, err_path_;
};

// A fresh folder under the system temp folder, removed with its contents on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }
  [[nodiscard]] fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

[[nodiscard]] std::string read_bytes(const fs::path& path);
void write_bytes(const fs::path& path, const std::string& bytes);
[[nodiscard]] nlohmann::json read_json(const fs::path& path);

// The first column of every row `sql` gives on the SQLite database at `path` (NULL as ""); the
// database may be in use by a running evbatch (WAL mode lets it be read meanwhile). An error
// (no such file, table or column) fails the test and gives no rows.
[[nodiscard]] std::vector<std::string> query_db(const fs::path& path, const std::string& sql);

// Every regular file under `root`: relative path -> bytes.
[[nodiscard]] std::map<std::string, std::string> tree_contents(const fs::path& root);

// Expects two output trees to hold the same files with the same bytes, except `ignored` (relative
// paths). Reports each difference; returns true when there is none.
[[nodiscard]] bool same_outputs(const fs::path& expected, const fs::path& actual,
                                const std::vector<std::string>& ignored = {"summary.json"});

// Folder holding the zoo meshes (cow.off, ...): <repo>/data/zoo/meshes when fetched there, else
// unpacked once per process from Debian's libcgal-demo archive with scripts/fetch-zoo-meshes.sh.
// Empty when neither is possible (tests then skip).
[[nodiscard]] std::optional<fs::path> zoo_meshes_dir();

// In a TEST body: binds `meshes` to the zoo meshes folder, or skips the test with a message.
#define REQUIRE_ZOO(meshes)                                                                        \
  const std::optional<fs::path> meshes##_found = zoo_meshes_dir();                                 \
  if (!meshes##_found) {                                                                           \
    GTEST_SKIP() << "zoo meshes absent: run scripts/fetch-zoo-meshes.sh data/zoo (needs Debian's " \
                    "libcgal-demo)";                                                               \
  }                                                                                                \
  const fs::path meshes = *meshes##_found
[[nodiscard]] fs::path zoo_landmarks(const std::string& id);  // configs/zoo/landmarks/<id>...

// The SMAL_r data set (meshes/, landmarks/) under EVBATCH_SHARED_DIR, when present.
[[nodiscard]] std::optional<fs::path> smal_dir();

// One model entry of a run config.
[[nodiscard]] nlohmann::json model_entry(const std::string& id, const fs::path& mesh,
                                         const std::optional<fs::path>& landmarks,
                                         const std::string& model_class);

// Writes a run config (output_dir "out", cache_dir "cache", beside it) into `dir`; returns its
// path.
fs::path write_run_config(const fs::path& dir, const nlohmann::json& models,
                          const std::string& name = "e2e");

}  // namespace evbatch::e2e
