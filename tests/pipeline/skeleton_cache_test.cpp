#include "evbatch/pipeline/skeleton_cache.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "evbatch/pipeline/content_hash.h"
#include "test_dir.h"

namespace evbatch::pipeline {
namespace {

namespace fs = std::filesystem;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::vector<std::string> files_under(const fs::path& root) {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) files.push_back(fs::relative(entry.path(), root).string());
  }
  return files;
}

class SkeletonCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = testing::fresh_test_dir("evbatch-cache-test");
    directory_ = (root_ / "nested" / "cache").string();  // parents created by the cache
  }
  void TearDown() override { fs::remove_all(root_); }

  fs::path root_;
  std::string directory_;
  const std::string key_ = make_cache_key(content_hash_hex("mesh bytes"), R"({"omega_h":1.0})", 1);
};

TEST(MakeCacheKey, DependsOnEveryInput) {
  const std::string mesh = content_hash_hex("mesh");
  const std::string key = make_cache_key(mesh, R"({"a":1})", 1);
  EXPECT_TRUE(is_content_hash_hex(key)) << key;
  EXPECT_EQ(key, make_cache_key(mesh, R"({"a":1})", 1));
  EXPECT_NE(key, make_cache_key(content_hash_hex("mesh2"), R"({"a":1})", 1));
  EXPECT_NE(key, make_cache_key(mesh, R"({"a":2})", 1));
  EXPECT_NE(key, make_cache_key(mesh, R"({"a":1})", 2));
  // Length prefixes keep field boundaries: moving bytes between fields changes the key.
  EXPECT_NE(make_cache_key("ab", "c", 1), make_cache_key("a", "bc", 1));
}

TEST_F(SkeletonCacheTest, CreatesDirectoryAndShardsEntries) {
  const SkeletonCache cache(directory_);
  EXPECT_TRUE(fs::is_directory(directory_));
  EXPECT_EQ(cache.entry_path(key_), directory_ + "/" + key_.substr(0, 2) + "/" + key_ + ".skel");
  EXPECT_THROW((void)cache.entry_path("../../etc/passwd"), std::invalid_argument);
  EXPECT_THROW((void)cache.entry_path(std::string(32, 'G')), std::invalid_argument);
}

TEST_F(SkeletonCacheTest, MissThenHitReturnsPayload) {
  const SkeletonCache cache(directory_);
  EXPECT_EQ(cache.load(key_).status, SkeletonCache::LoadResult::kMiss);
  std::string payload = "{\"nodes\":[]}\n";
  payload += std::string(3, '\0') + "binary\xff";
  cache.store(key_, payload);
  const auto loaded = cache.load(key_);
  ASSERT_EQ(loaded.status, SkeletonCache::LoadResult::kHit) << loaded.problem;
  EXPECT_EQ(loaded.payload, payload);
  EXPECT_TRUE(loaded.problem.empty());
  // A second cache object over the same directory (another process, later) sees it too.
  EXPECT_EQ(SkeletonCache(directory_).load(key_).payload, payload);
  // Other keys still miss; an empty payload is a valid entry.
  const std::string other = content_hash_hex("other");
  EXPECT_EQ(cache.load(other).status, SkeletonCache::LoadResult::kMiss);
  cache.store(other, "");
  const auto empty = cache.load(other);
  EXPECT_EQ(empty.status, SkeletonCache::LoadResult::kHit) << empty.problem;
  EXPECT_EQ(empty.payload, "");
}

TEST_F(SkeletonCacheTest, StoreReplacesExistingEntry) {
  const SkeletonCache cache(directory_);
  cache.store(key_, "first");
  cache.store(key_, "second, longer");
  EXPECT_EQ(cache.load(key_).payload, "second, longer");
  EXPECT_EQ(files_under(directory_).size(), 1u);
}

struct Corruption {
  const char* name;
  std::string (*damage)(const std::string& entry);
  const char* expected_problem;
};

TEST_F(SkeletonCacheTest, DetectsCorruptionAndRecoversByStoringOver) {
  const std::string payload = "the skeleton payload, long enough to damage in the middle";
  const std::vector<Corruption> corruptions = {
      {"flipped payload byte",
       [](const std::string& e) {
         std::string d = e;
         d[d.size() - 10] ^= 0x01;
         return d;
       },
       "checksum mismatch"},
      {"truncated", [](const std::string& e) { return e.substr(0, e.size() - 7); },
       "truncated: expected 57 payload bytes, got 50"},
      {"appended", [](const std::string& e) { return e + "x"; }, "trailing data"},
      {"garbage header", [](const std::string& e) { return "garbage" + e.substr(7); },
       "bad header"},
      {"no header line", [](const std::string&) { return std::string(300, 'z'); }, "bad header"},
      {"empty file", [](const std::string&) { return std::string(); }, "bad header"},
      {"unknown version",
       [](const std::string& e) { return "EVBSKEL 99" + e.substr(e.find(' ', 8)); },
       "unknown format version 99"},
      {"bad checksum field",
       [](const std::string& e) {
         return e.substr(0, e.find('\n') - 1) + "Z" + e.substr(e.find('\n'));
       },
       "bad header: checksum"},
  };
  ASSERT_EQ(payload.size(), 57u);
  const SkeletonCache cache(directory_);
  const std::string path = cache.entry_path(key_);
  for (const Corruption& corruption : corruptions) {
    SCOPED_TRACE(corruption.name);
    cache.store(key_, payload);
    const std::string intact = read_file(path);
    write_file(path, corruption.damage(intact));
    const auto damaged = cache.load(key_);
    ASSERT_EQ(damaged.status, SkeletonCache::LoadResult::kCorrupt);
    EXPECT_TRUE(damaged.payload.empty()) << "a corrupt entry must not hand out its payload";
    EXPECT_NE(damaged.problem.find(path), std::string::npos) << damaged.problem;
    EXPECT_NE(damaged.problem.find(corruption.expected_problem), std::string::npos)
        << damaged.problem;
    // The caller recomputes and stores over the corrupt entry.
    cache.store(key_, payload);
    const auto recovered = cache.load(key_);
    ASSERT_EQ(recovered.status, SkeletonCache::LoadResult::kHit) << recovered.problem;
    EXPECT_EQ(recovered.payload, payload);
  }
}

TEST_F(SkeletonCacheTest, UnreadableEntryIsCorruptNotMiss) {
  const SkeletonCache cache(directory_);
  fs::create_directories(cache.entry_path(key_));  // a directory where the entry should be
  const auto result = cache.load(key_);
  EXPECT_EQ(result.status, SkeletonCache::LoadResult::kCorrupt);
  EXPECT_NE(result.problem.find(cache.entry_path(key_)), std::string::npos) << result.problem;
}

TEST_F(SkeletonCacheTest, ConcurrentWritersNeverExposeAPartialEntry) {
  const SkeletonCache cache(directory_);
  // Large enough that a non-atomic writer would be caught mid-write by the reader.
  std::string payload(256 << 10, '\0');
  for (std::size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<char>(i % 253);
  constexpr int kWriters = 3;
  constexpr int kStoresPerWriter = 200;

  std::vector<pid_t> children;
  for (int w = 0; w < kWriters; ++w) {
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0) << "fork failed";
    if (pid == 0) {
      int status = 0;
      try {
        const SkeletonCache child_cache(directory_);
        for (int i = 0; i < kStoresPerWriter; ++i) child_cache.store(key_, payload);
      } catch (...) {
        status = 1;
      }
      ::_exit(status);  // skip gtest's teardown in the child
    }
    children.push_back(pid);
  }

  int hits = 0;
  int misses = 0;
  int corrupt = 0;
  std::string first_problem;
  int running = kWriters;
  std::vector<int> exit_codes;
  while (running > 0) {
    const auto result = cache.load(key_);
    if (result.status == SkeletonCache::LoadResult::kHit) {
      ++hits;
      if (result.payload != payload) ++corrupt;
    } else if (result.status == SkeletonCache::LoadResult::kMiss) {
      ++misses;
    } else {
      ++corrupt;
      if (first_problem.empty()) first_problem = result.problem;
    }
    for (pid_t& child : children) {
      int status = 0;
      if (child > 0 && ::waitpid(child, &status, WNOHANG) == child) {
        --running;
        exit_codes.push_back(WIFEXITED(status) ? WEXITSTATUS(status) : 128);
        child = 0;
      }
    }
  }
  for (const int code : exit_codes) EXPECT_EQ(code, 0) << "a writer process failed";
  EXPECT_EQ(corrupt, 0) << first_problem;
  EXPECT_GT(hits, 0) << "the reader never saw the entry (misses: " << misses << ")";
  const auto final_load = cache.load(key_);
  ASSERT_EQ(final_load.status, SkeletonCache::LoadResult::kHit) << final_load.problem;
  EXPECT_EQ(final_load.payload, payload);
  const std::vector<std::string> files = files_under(directory_);
  ASSERT_EQ(files.size(), 1u) << "temp files left behind";
  EXPECT_EQ(files[0], key_.substr(0, 2) + "/" + key_ + ".skel");
  RecordProperty("reader_hits", hits);
  RecordProperty("reader_misses", misses);
}

TEST_F(SkeletonCacheTest, SweepRemovesOnlyStaleTemporaries) {
  const SkeletonCache cache(directory_);
  cache.store(key_, "entry");
  const fs::path shard = fs::path(cache.entry_path(key_)).parent_path();
  const fs::path stale = shard / (".tmp." + key_ + ".1.2.3.4");
  const fs::path fresh = shard / (".tmp." + key_ + ".5.6.7.8");
  write_file(stale.string(), "partial");
  write_file(fresh.string(), "in flight");
  fs::last_write_time(stale, fs::file_time_type::clock::now() - std::chrono::hours(2));
  // An old entry is never swept, however old.
  fs::last_write_time(cache.entry_path(key_),
                      fs::file_time_type::clock::now() - std::chrono::hours(48));

  const SkeletonCache::SweepResult swept = cache.sweep_temporaries();
  EXPECT_EQ(swept.temporaries_removed, 1);
  EXPECT_EQ(swept.temporaries_kept, 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(fresh));
  EXPECT_EQ(cache.load(key_).payload, "entry");
}

TEST_F(SkeletonCacheTest, StoreFailureNamesTheFile) {
  const SkeletonCache cache(directory_);
  // A regular file where the shard directory should be makes the store fail.
  write_file(directory_ + "/" + key_.substr(0, 2), "not a directory");
  try {
    cache.store(key_, "payload");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(directory_ + "/" + key_.substr(0, 2)),
              std::string::npos)
        << error.what();
  }
}

TEST_F(SkeletonCacheTest, AnEntryUnderAnotherKeysNameIsCorrupt) {
  const SkeletonCache cache(directory_);
  const std::string other = make_cache_key(content_hash_hex("other mesh"), R"({"omega_h":1.0})", 1);
  cache.store(other, "the other model's skeleton");
  fs::create_directories(fs::path(cache.entry_path(key_)).parent_path());
  fs::copy_file(cache.entry_path(other), cache.entry_path(key_));
  const SkeletonCache::LoadResult result = cache.load(key_);
  EXPECT_EQ(result.status, SkeletonCache::LoadResult::kCorrupt);
  EXPECT_NE(result.problem.find("belongs to key " + other), std::string::npos) << result.problem;
  EXPECT_TRUE(result.payload.empty());
}

TEST_F(SkeletonCacheTest, AnOlderFormatIsAMissAndAHugeEntryIsNotRead) {
  const SkeletonCache cache(directory_);
  fs::create_directories(fs::path(cache.entry_path(key_)).parent_path());
  write_file(cache.entry_path(key_), "EVBSKEL 1 5 " + content_hash_hex("hello") + "\nhello");
  EXPECT_EQ(cache.load(key_).status, SkeletonCache::LoadResult::kMiss);
  // A sparse file far larger than any skeleton: rejected by its size, without reading it.
  write_file(cache.entry_path(key_), "EVBSKEL");
  fs::resize_file(cache.entry_path(key_), kMaxSkeletonCacheEntryBytes * 64);
  const auto start = std::chrono::steady_clock::now();
  const SkeletonCache::LoadResult result = cache.load(key_);
  EXPECT_EQ(result.status, SkeletonCache::LoadResult::kCorrupt);
  EXPECT_NE(result.problem.find("not read"), std::string::npos) << result.problem;
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 5.0);
}

TEST_F(SkeletonCacheTest, AFolderOrAFifoAsAnEntryIsCorruptNotABlockedRead) {
  const SkeletonCache cache(directory_);
  fs::create_directories(cache.entry_path(key_));
  EXPECT_NE(cache.load(key_).problem.find("not a regular file"), std::string::npos);
  fs::remove(cache.entry_path(key_));
  ASSERT_EQ(::mkfifo(cache.entry_path(key_).c_str(), 0644), 0);
  EXPECT_NE(cache.load(key_).problem.find("not a regular file"), std::string::npos);
  cache.store(key_, "payload");  // replaces the FIFO
  EXPECT_EQ(cache.load(key_).payload, "payload");
}

TEST_F(SkeletonCacheTest, AReadOnlyCacheNeverWrites) {
  SkeletonCacheOptions read_only;
  read_only.read_only = true;
  EXPECT_THROW(SkeletonCache(directory_, read_only), std::runtime_error);  // not created
  { const SkeletonCache writable(directory_); writable.store(key_, "kept"); }
  const SkeletonCache cache(directory_, read_only);
  EXPECT_EQ(cache.load(key_).payload, "kept");
  const std::string other = make_cache_key(content_hash_hex("other"), "{}", 1);
  cache.store(other, "dropped");
  EXPECT_EQ(cache.load(other).status, SkeletonCache::LoadResult::kMiss);
}

}  // namespace
}  // namespace evbatch::pipeline
