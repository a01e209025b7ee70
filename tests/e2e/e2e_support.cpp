#include "e2e_support.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <stdexcept>

#ifndef EVBATCH_BINARY
#error "EVBATCH_BINARY (the evbatch executable) must be defined by the build"
#endif

namespace evbatch::e2e {

std::string evbatch_binary() { return EVBATCH_BINARY; }

std::vector<std::string> query_db(const fs::path& path, const std::string& sql) {
  std::vector<std::string> rows;
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << path << ": " << (db != nullptr ? sqlite3_errmsg(db) : "cannot open");
    sqlite3_close(db);
    return rows;
  }
  sqlite3_busy_timeout(db, 5000);
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << path << ": " << sql << ": " << sqlite3_errmsg(db);
  } else {
    int code;
    while ((code = sqlite3_step(s)) == SQLITE_ROW) {
      const unsigned char* v = sqlite3_column_text(s, 0);
      rows.emplace_back(v != nullptr ? reinterpret_cast<const char*>(v) : "");
    }
    if (code != SQLITE_DONE) ADD_FAILURE() << path << ": " << sql << ": " << sqlite3_errmsg(db);
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
  return rows;
}

namespace {

pid_t spawn(const std::vector<std::string>& args, const fs::path& out_path,
            const fs::path& err_path, bool own_group, const std::string& binary = "") {
  std::vector<std::string> full = {binary.empty() ? evbatch_binary() : binary};
  full.insert(full.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : full) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int out_fd = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const int err_fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out_fd < 0 || err_fd < 0) throw std::runtime_error("cannot create " + out_path.string());
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    if (own_group) ::setpgid(0, 0);
    ::dup2(out_fd, STDOUT_FILENO);
    ::dup2(err_fd, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (own_group) ::setpgid(pid, pid);  // also from the parent: no race with kill_group()
  ::close(out_fd);
  ::close(err_fd);
  return pid;
}

ProcessResult collect(int status, const fs::path& out_path, const fs::path& err_path) {
  ProcessResult r;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = read_bytes(out_path);
  r.err = read_bytes(err_path);
  return r;
}

std::string unique_name(const std::string& tag) {
  static std::atomic<int> counter{0};
  return tag + "." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
}

}  // namespace

ProcessResult run_evbatch(const std::vector<std::string>& args, const fs::path& scratch,
                          const std::string& binary) {
  fs::create_directories(scratch);
  const std::string name = unique_name("evbatch");
  const fs::path out_path = scratch / (name + ".stdout");
  const fs::path err_path = scratch / (name + ".stderr");
  const pid_t pid = spawn(args, out_path, err_path, false, binary);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return collect(status, out_path, err_path);
}

RunningEvbatch::RunningEvbatch(const std::vector<std::string>& args, const fs::path& scratch) {
  fs::create_directories(scratch);
  const std::string name = unique_name("evbatch-bg");
  out_path_ = scratch / (name + ".stdout");
  err_path_ = scratch / (name + ".stderr");
  pid_ = spawn(args, out_path_, err_path_, true);
}

RunningEvbatch::~RunningEvbatch() {
  if (!reaped_) {
    kill_group();
    (void)wait();
  }
}

bool RunningEvbatch::exited() {
  if (reaped_) return true;
  const pid_t done = ::waitpid(pid_, &status_, WNOHANG);
  if (done == pid_) reaped_ = true;
  return reaped_;
}

void RunningEvbatch::kill_group() { ::kill(-pid_, SIGKILL); }

ProcessResult RunningEvbatch::wait() {
  while (!reaped_) {
    if (::waitpid(pid_, &status_, 0) == pid_)
      reaped_ = true;
    else if (errno != EINTR)
      break;
  }
  return collect(status_, out_path_, err_path_);
}

TempDir::TempDir(const std::string& tag) {
  path_ = fs::temp_directory_path() / unique_name("evbatch-e2e-" + tag);
  fs::remove_all(path_);
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  if (std::getenv("EVBATCH_E2E_KEEP") != nullptr) return;  // for debugging a failure
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path.string());
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  if (path.has_parent_path()) fs::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

nlohmann::json read_json(const fs::path& path) { return nlohmann::json::parse(read_bytes(path)); }

std::map<std::string, std::string> tree_contents(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) {
      files[fs::relative(entry.path(), root).string()] = read_bytes(entry.path());
    }
  }
  return files;
}

bool same_outputs(const fs::path& expected, const fs::path& actual,
                  const std::vector<std::string>& ignored) {
  const std::set<std::string> skip(ignored.begin(), ignored.end());
  std::map<std::string, std::string> a = tree_contents(expected), b = tree_contents(actual);
  for (const std::string& name : skip) a.erase(name), b.erase(name);
  bool same = true;
  for (const auto& [name, bytes] : a) {
    const auto it = b.find(name);
    if (it == b.end()) {
      ADD_FAILURE() << name << ": in " << expected << " but not in " << actual;
      same = false;
    } else if (it->second != bytes) {
      ADD_FAILURE() << name << ": differs between " << expected << " and " << actual;
      same = false;
    }
  }
  for (const auto& [name, bytes] : b) {
    if (a.count(name) == 0) {
      ADD_FAILURE() << name << ": in " << actual << " but not in " << expected;
      same = false;
    }
  }
  if (a.empty()) {
    ADD_FAILURE() << "no output files in " << expected;
    same = false;
  }
  return same;
}

std::optional<fs::path> zoo_meshes_dir() {
  static const std::vector<std::string> needed = {"cow.off", "elephant.off", "triceratops.off"};
  auto complete = [](const fs::path& dir) {
    for (const std::string& n : needed) {
      if (!fs::is_regular_file(dir / n)) return false;
    }
    return true;
  };
  const fs::path in_repo = fs::path(EVBATCH_SOURCE_DIR) / "data" / "zoo" / "meshes";
  if (complete(in_repo)) return in_repo;

  // Unpack from the libcgal-demo archive into a per-user folder, once per process.
  static std::once_flag once;
  static std::optional<fs::path> fetched;
  std::call_once(once, [&] {
    const char* env = std::getenv("EVBATCH_CGAL_DATA_ARCHIVE");
    const fs::path archive = env ? env : "/usr/share/doc/libcgal-dev/data.tar.gz";
    if (!fs::is_regular_file(archive)) return;
    const fs::path dest =
        fs::temp_directory_path() / ("evbatch-e2e-zoo-" + std::to_string(::getuid()));
    const std::string command = "'" + std::string(EVBATCH_SOURCE_DIR) +
                                "/scripts/fetch-zoo-meshes.sh' '" + dest.string() +
                                "' >/dev/null 2>&1";
    if (std::system(command.c_str()) == 0 && complete(dest / "meshes")) fetched = dest / "meshes";
  });
  return fetched;
}

fs::path zoo_landmarks(const std::string& id) {
  return fs::path(EVBATCH_SOURCE_DIR) / "configs" / "zoo" / "landmarks" / (id + ".landmarks.json");
}

std::optional<fs::path> smal_dir() {
  const fs::path dir = fs::path(EVBATCH_SHARED_DIR) / "datasets" / "smal_r";
  if (fs::is_directory(dir / "meshes") && fs::is_directory(dir / "landmarks")) return dir;
  return std::nullopt;
}

nlohmann::json model_entry(const std::string& id, const fs::path& mesh,
                           const std::optional<fs::path>& landmarks,
                           const std::string& model_class) {
  nlohmann::json m = {{"id", id}, {"mesh", mesh.string()}, {"class", model_class}};
  if (landmarks) m["landmarks"] = landmarks->string();
  return m;
}

fs::path write_run_config(const fs::path& dir, const nlohmann::json& models,
                          const std::string& name) {
  const nlohmann::json config = {{"name", name},
                                 {"models", models},
                                 {"pairs", "all"},
                                 {"output_dir", "out"},
                                 {"cache_dir", "cache"}};
  const fs::path path = dir / "config.json";
  write_bytes(path, config.dump(2) + "\n");
  return path;
}

}  // namespace evbatch::e2e
