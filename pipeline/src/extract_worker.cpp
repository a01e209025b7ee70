#include "evbatch/pipeline/extract_worker.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <thread>
#include <vector>

#include "evbatch/mesh/read_mesh.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/options_json.h"
#include "evbatch/pipeline/skeleton_io.h"

namespace evbatch::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

std::string current_executable() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) throw std::runtime_error("cannot resolve /proc/self/exe: " + error.message());
  return self.string();
}

json display_mesh_json(const mesh::TriangleMesh& mesh) {
  json vertices = json::array(), triangles = json::array();
  for (const Eigen::Vector3d& p : mesh.vertices) {
    for (int k = 0; k < 3; ++k) vertices.push_back(p[k]);
  }
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) triangles.push_back(t[k]);
  }
  return {{"vertices", vertices}, {"triangles", triangles}};
}

json extraction_payload(const std::string& mesh_path, const mesh::SkeletonExtractionOptions& options) {
  const mesh::TriangleMesh input = mesh::read_mesh(mesh_path);
  const mesh::SkeletonExtractionResult r = mesh::extract_skeleton(input, options);
  const mesh::MeshCheck& c = r.input_check;
  json check = {{"vertices", c.vertices},
                {"triangles", c.triangles},
                {"components", c.components},
                {"degenerate_triangles", c.degenerate_triangles},
                {"boundary_edges", c.boundary_edges},
                {"non_manifold_edges", c.non_manifold_edges},
                {"non_manifold_vertices", c.non_manifold_vertices},
                {"isolated_vertices", c.isolated_vertices},
                {"bbox_diagonal", c.bbox_diagonal},
                {"bbox_min", {c.bbox_min.x(), c.bbox_min.y(), c.bbox_min.z()}},
                {"bbox_max", {c.bbox_max.x(), c.bbox_max.y(), c.bbox_max.z()}},
                {"problems", c.problems()}};
  return {{"format", "evbatch.skeleton_extraction"},
          {"version", kExtractionPayloadVersion},
          {"skeleton", skeleton_to_json(r.skeleton)},
          {"input_check", check},
          {"wrapped", r.wrapped},
          {"wrap_reason", r.wrap_reason},
          {"repair",
           {{"action", r.repair.action},
            {"input_vertices_kept", r.repair.input_vertices_kept},
            {"reason", r.repair.reason},
            {"holes", r.repair.holes},
            {"holes_filled", r.repair.holes_filled},
            {"pieces_dropped", r.repair.pieces_dropped},
            {"parts_united", r.repair.parts_united},
            {"self_intersection_faces_removed", r.repair.self_intersection_faces_removed},
            {"largest_hole_boundary", r.repair.largest_hole_boundary},
            {"alpha", r.repair.alpha},
            {"alpha_rule", r.repair.alpha_rule},
            {"offset", r.repair.offset},
            {"wrap_components_dropped", r.repair.wrap_components_dropped}}},
          {"remesh",
           {{"remeshed", r.remesh.remeshed},
            {"note", r.remesh.note},
            {"target_edge_length", r.remesh.target_edge_length},
            {"vertices_before", r.remesh.vertices_before},
            {"vertices_after", r.remesh.vertices_after},
            {"median_thickness", r.remesh.median_thickness},
            {"rays_missed_share", r.remesh.rays_missed_share}}},
          {"display_mesh", display_mesh_json(r.display_mesh)},
          {"skeletonised_vertices", r.skeletonised_vertices},
          {"skeletonised_triangles", r.skeletonised_triangles},
          {"seconds",
           {{"repair", r.repair_seconds}, {"skeleton", r.skeleton_seconds}, {"radius", r.radius_seconds}}}};
}

int run_extract_worker(int argc, char** argv) {
  std::string mesh_path, options_text, out_path;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--mesh") mesh_path = argv[i + 1];
    else if (flag == "--options") options_text = argv[i + 1];
    else if (flag == "--out") out_path = argv[i + 1];
  }
  if (mesh_path.empty() || out_path.empty()) {
    std::fprintf(stderr, "%s: needs --mesh, --options and --out\n", kExtractWorkerCommand);
    return 64;
  }
  try {
    mesh::SkeletonExtractionOptions extraction;
    read_options(json::parse(options_text), "extract-worker options", "", extraction);
    std::string payload;
    try {
      payload = extraction_payload(mesh_path, extraction).dump();
    } catch (const std::bad_alloc&) {
      struct rlimit limit {};
      ::getrlimit(RLIMIT_AS, &limit);
      const std::string mib = limit.rlim_cur == RLIM_INFINITY
                                  ? std::string("the machine's memory")
                                  : std::to_string(limit.rlim_cur >> 20) + " MiB";
      try {
        write_file_atomic(out_path, json{{"error", "mesh too large: extraction needs more than " + mib +
                                                       " (skeleton.extraction_memory_megabytes)"}}
                                        .dump());
      } catch (...) {
      }
      return kExitTooLarge;
    }
    write_file_atomic(out_path, payload);
    return 0;
  } catch (const DiskFullError&) {
    return kExitDiskFull;
  } catch (const std::exception& e) {
    try {
      write_file_atomic(out_path, json{{"error", e.what()}}.dump());
    } catch (...) {
    }
    return 2;
  }
}

namespace {

constexpr const char* kScratchLockName = "lock";

// Runs `body`; a filesystem error for a full disk becomes DiskFullError naming `path`.
template <class Body>
void on_scratch(const fs::path& path, Body&& body) {
  try {
    body();
  } catch (const fs::filesystem_error& e) {
    if (is_disk_full_errno(e.code().value())) throw DiskFullError(path.string(), e.what());
    throw;
  }
}

}  // namespace

int sweep_extraction_scratch(const std::string& scratch_dir, double older_than_seconds) {
  int removed = 0;
  std::error_code error;
  const auto now = fs::file_time_type::clock::now();
  std::vector<fs::path> stale;
  for (const fs::directory_entry& entry : fs::directory_iterator(scratch_dir, error)) {
    if (entry.path().filename().string().rfind("extract.", 0) != 0) continue;
    std::error_code entry_error;
    if (!entry.is_directory(entry_error) || entry.is_symlink(entry_error)) continue;
    const auto modified = fs::last_write_time(entry.path(), entry_error);
    if (entry_error || now - modified < std::chrono::duration<double>(older_than_seconds)) continue;
    // A running extraction holds its folder's lock; a folder whose lock can be taken is orphaned.
    const std::string lock_path = (entry.path() / kScratchLockName).string();
    const int fd = ::open(lock_path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
      const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
      ::close(fd);
      if (!free) continue;
    }
    stale.push_back(entry.path());
  }
  for (const fs::path& path : stale) {
    std::error_code remove_error;
    if (fs::remove_all(path, remove_error) > 0 && !remove_error) ++removed;
  }
  return removed;
}

ChildExtraction extract_in_child_process(const std::string& executable, const std::string& mesh_path,
                                         const mesh::SkeletonExtractionOptions& options,
                                         const ChildLimits& limits, const std::string& scratch_dir) {
  static std::atomic<unsigned long> counter{0};
  ChildExtraction result;
  const auto start = std::chrono::steady_clock::now();
  // The child runs inside its own folder and sees only fixed relative names ("mesh.off",
  // "out.json"), so its log and its crash output name nothing of the caller's layout.
  const fs::path work = fs::path(scratch_dir) / ("extract." + std::to_string(::getpid()) + "." +
                                                 std::to_string(counter.fetch_add(1)));
  const std::string mesh_link = "mesh" + fs::path(mesh_path).extension().string();
  on_scratch(work, [&] {
    std::error_code work_error;
    fs::remove_all(work, work_error);
    fs::create_directories(work);
    fs::create_symlink(fs::absolute(mesh_path), work / mesh_link);
  });
  // Held while the child runs, so that a sweep by another process leaves this folder alone.
  const int lock_fd =
      ::open((work / kScratchLockName).c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (lock_fd < 0 && is_disk_full_errno(errno)) throw DiskFullError(work.string());
  if (lock_fd >= 0) (void)::flock(lock_fd, LOCK_EX);
  struct ScratchGuard {
    fs::path work;
    int lock_fd;
    ~ScratchGuard() {
      std::error_code error;
      fs::remove_all(work, error);
      if (lock_fd >= 0) ::close(lock_fd);
    }
  } guard{work, lock_fd};
  const std::string work_dir = work.string();
  const std::string out_path = (work / "out.json").string();
  const std::string log_path = (work / "log.txt").string();
  // Exactly the extraction options, which are in the cache key.
  const std::string options_text = options_to_json(options).dump();
  // Everything the child needs is prepared before fork(): after it, only async-signal-safe calls.
  std::vector<std::string> args = {executable,  kExtractWorkerCommand, "--mesh", mesh_link,
                                   "--options", options_text,          "--out",  "out.json"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  const pid_t parent = ::getpid();
  struct rlimit memory {};
  memory.rlim_cur = memory.rlim_max = limits.memory_bytes > 0 ? limits.memory_bytes : RLIM_INFINITY;
  const pid_t pid = ::fork();
  if (pid < 0) {
    result.error = mesh_path + ": cannot start the extraction process: " + std::strerror(errno);
    if (log_fd >= 0) ::close(log_fd);
    return result;
  }
  if (pid == 0) {
    // Dies with the parent (a kill -9 of evbatch leaves no extraction running); the parent may
    // have died between fork() and prctl().
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(125);
    if (limits.memory_bytes > 0) ::setrlimit(RLIMIT_AS, &memory);
    if (log_fd >= 0) {
      ::dup2(log_fd, STDOUT_FILENO);
      ::dup2(log_fd, STDERR_FILENO);
    }
    if (::chdir(work_dir.c_str()) != 0) ::_exit(126);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (log_fd >= 0) ::close(log_fd);
  int status = 0;
  bool timed_out = false;
  while (true) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) break;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (limits.timeout_seconds > 0 && elapsed > limits.timeout_seconds) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (WIFEXITED(status) && WEXITSTATUS(status) == kExitDiskFull) {
    throw DiskFullError(work_dir, "the skeleton extraction of " + mesh_path + " could not write its result");
  }
  // The child's own files are small; a bounded read keeps a runaway log from costing memory.
  constexpr std::uint64_t kMaxChildFile = std::uint64_t{512} << 20;
  std::string payload;
  std::error_code exists_error;
  try {
    if (fs::exists(out_path, exists_error)) payload = read_file(out_path, kMaxChildFile);
  } catch (const std::exception& e) {
    result.error = mesh_path + ": cannot read the extraction result: " + e.what();
    return result;
  }
  std::string log;
  try {
    if (fs::exists(log_path, exists_error)) log = read_file(log_path, kMaxChildFile);
  } catch (const std::exception&) {
  }
  std::string reason;
  if (timed_out) {
    reason = "skeleton extraction timed out after " + std::to_string(limits.timeout_seconds) + " s";
  } else if (WIFSIGNALED(status)) {
    reason = std::string("skeleton extraction crashed (signal ") + ::strsignal(WTERMSIG(status)) + ")";
  } else if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !payload.empty()) {
    result.ok = true;
    result.payload = std::move(payload);
    return result;
  } else {
    try {
      reason = json::parse(payload).at("error").get<std::string>();
    } catch (...) {
      reason = "skeleton extraction failed (exit " +
               std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")";
    }
  }
  if (!log.empty()) {
    const std::size_t keep = 400;
    reason += "; child output: " + (log.size() > keep ? log.substr(log.size() - keep) : log);
  }
  // The child named the mesh by its link; the message names the real file once, in front.
  const std::string link_prefix = mesh_link + ": ";
  if (reason.rfind(link_prefix, 0) == 0) reason.erase(0, link_prefix.size());
  for (std::size_t at = reason.find(mesh_link); at != std::string::npos;
       at = reason.find(mesh_link, at + mesh_path.size())) {
    reason.replace(at, mesh_link.size(), mesh_path);
  }
  result.error = mesh_path + ": " + reason;
  return result;
}

}  // namespace evbatch::pipeline
