// Determinism of extraction through the CLI: `evbatch skeleton MESH --json F` gives the same
// bytes every time, also after another mesh, and the same skeleton as a batch run exports.

#include <gtest/gtest.h>

#include "e2e_support.h"

namespace evbatch::e2e {
namespace {

using nlohmann::json;

TEST(E2eSkeleton, RepeatedExtractionIsByteIdentical) {
  const std::optional<fs::path> meshes = zoo_meshes_dir();
  if (!meshes) GTEST_SKIP() << "zoo meshes absent: run scripts/fetch-zoo-meshes.sh data/zoo";
  TempDir dir("skeleton");
  const fs::path cow = *meshes / "cow.off", elephant = *meshes / "elephant.off";
  auto extract = [&](const fs::path& mesh, const std::string& name) {
    const fs::path json_path = dir / (name + ".json"), obj_path = dir / (name + ".obj");
    const ProcessResult r = run_evbatch(
        {"skeleton", mesh.string(), "--json", json_path.string(), "--obj", obj_path.string()},
        dir / "logs");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("junctions"), std::string::npos) << r.out;
    return std::make_pair(read_bytes(json_path), read_bytes(obj_path));
  };
  const auto first = extract(cow, "cow1");
  const auto second = extract(cow, "cow2");
  const auto other = extract(elephant, "elephant");
  const auto after_other = extract(cow, "cow3");
  ASSERT_FALSE(first.first.empty());
  EXPECT_TRUE(first.first == second.first) << "cow skeleton JSON differs between two runs";
  EXPECT_TRUE(first.first == after_other.first) << "cow skeleton JSON differs after another mesh";
  EXPECT_TRUE(first.second == second.second) << "cow OBJ differs between two runs";
  EXPECT_TRUE(first.second == after_other.second) << "cow OBJ differs after another mesh";
  EXPECT_FALSE(first.first == other.first);

  const json skeleton = json::parse(first.first);
  ASSERT_TRUE(skeleton.contains("skeleton"));
  ASSERT_TRUE(skeleton.contains("features"));

  // A batch run (cache, thread pool) exports the same simplified skeleton and feature nodes.
  const json config = {{"name", "one"},
                       {"models", {model_entry("cow", cow, std::nullopt, "quadruped")}},
                       {"output_dir", "out"},
                       {"cache_dir", "cache"}};
  write_bytes(dir / "config.json", config.dump());
  const ProcessResult run = run_evbatch(
      {"--config", (dir / "config.json").string(), "--quiet", "--threads", "2"}, dir / "logs");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json exported = read_json(dir / "out" / "skeletons" / "cow.json");
  EXPECT_EQ(exported.at("skeleton"), skeleton.at("skeleton"));
  EXPECT_EQ(exported.at("features"), skeleton.at("features"));
  EXPECT_TRUE(read_bytes(dir / "out" / "skeletons" / "cow.obj") == first.second);
}

// Cache entries (regular files outside the cache's tmp/ folder).
int cache_entries(const fs::path& cache) {
  int count = 0;
  if (!fs::exists(cache)) return 0;
  for (const auto& entry : fs::recursive_directory_iterator(cache)) {
    const bool in_tmp = entry.path().lexically_relative(cache).begin()->string() == "tmp";
    if (entry.is_regular_file() && !in_tmp) ++count;
  }
  return count;
}

TEST(E2eSkeleton, DirectCommandsShareTheSkeletonCache) {
  const std::optional<fs::path> meshes = zoo_meshes_dir();
  if (!meshes) GTEST_SKIP() << "zoo meshes absent: run scripts/fetch-zoo-meshes.sh data/zoo";
  TempDir dir("skeleton_cache");
  const fs::path cow = *meshes / "cow.off", elephant = *meshes / "elephant.off";
  const fs::path cache = dir / "cache";
  const ProcessResult first = run_evbatch(
      {"skeleton", cow.string(), "--cache", cache.string(), "--json", (dir / "a.json").string()},
      dir / "logs");
  ASSERT_EQ(first.exit_code, 0) << first.err;
  EXPECT_EQ(cache_entries(cache), 1);
  // The second line says what the extraction decided and where the skeleton came from.
  EXPECT_NE(first.out.find("  repair "), std::string::npos) << first.out;
  EXPECT_NE(first.out.find(" raw nodes, junctions "), std::string::npos) << first.out;
  EXPECT_EQ(first.out.find("from the cache"), std::string::npos) << first.out;
  const ProcessResult match =
      run_evbatch({"match", cow.string(), elephant.string(), "--cache", cache.string(), "--out",
                   (dir / "match.json").string()},
                  dir / "logs");
  ASSERT_EQ(match.exit_code, 0) << match.err;
  EXPECT_EQ(cache_entries(cache), 2);  // the cow came from the cache, the elephant was added
  EXPECT_TRUE(read_json(dir / "match.json").at("pairs").is_array());
  const ProcessResult again = run_evbatch(
      {"skeleton", cow.string(), "--cache", cache.string(), "--json", (dir / "b.json").string()},
      dir / "logs");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(cache_entries(cache), 2);
  EXPECT_NE(again.out.find("from the cache"), std::string::npos) << again.out;
  EXPECT_TRUE(read_bytes(dir / "a.json") == read_bytes(dir / "b.json"));
  // --no-cache neither reads nor writes the cache.
  const ProcessResult skipped = run_evbatch({"skeleton", cow.string(), "--cache", cache.string(),
                                             "--no-cache", "--json", (dir / "d.json").string()},
                                            dir / "logs");
  ASSERT_EQ(skipped.exit_code, 0) << skipped.err;
  EXPECT_TRUE(read_bytes(dir / "a.json") == read_bytes(dir / "d.json"));
  const ProcessResult skipped_new =
      run_evbatch({"skeleton", (*meshes / "bull.off").string(), "--cache", cache.string(), "--no-cache"},
                  dir / "logs");
  ASSERT_EQ(skipped_new.exit_code, 0) << skipped_new.err;
  EXPECT_EQ(cache_entries(cache), 2);
  // Without --cache and --config nothing is cached, and the skeleton is the same.
  const ProcessResult uncached =
      run_evbatch({"skeleton", cow.string(), "--json", (dir / "c.json").string()}, dir / "logs");
  ASSERT_EQ(uncached.exit_code, 0) << uncached.err;
  EXPECT_TRUE(read_bytes(dir / "a.json") == read_bytes(dir / "c.json"));
}

}  // namespace
}  // namespace evbatch::e2e
